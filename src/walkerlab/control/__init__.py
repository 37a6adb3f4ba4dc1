"""Control of recurrent motions through discontinuities (paper 5).

- :mod:`walkerlab.control.discontinuity`: the linearised return map with a control input
  (``A``, ``b`` and the hidden-state input ``b₀``) from one uncontrolled orbit, feedback laws,
  predicted multipliers, root loci and gain design;
- :mod:`walkerlab.control.inputs`: how the scalar control sets model parameters (one
  parameter, or several points turned about an axis);
- :mod:`walkerlab.control.simulation`: controlled simulations, multipliers measured from
  them, basins of attraction.
"""

from .discontinuity import (ControlLinearisation, ControlledMap, FeedbackLaw,
                            minimise_spectral_radius, multiplier_distance, place_multipliers,
                            root_locus)
from .inputs import ControlInput, ParameterInput, RotationInput
from .simulation import (Basin, ControlRun, basin_of_attraction, measure_multipliers,
                         returns_to_orbit, simulate_control)

__all__ = ["Basin", "ControlInput", "ControlLinearisation", "ControlRun", "ControlledMap",
           "FeedbackLaw", "ParameterInput", "RotationInput",
           "basin_of_attraction", "measure_multipliers", "minimise_spectral_radius",
           "multiplier_distance", "place_multipliers", "returns_to_orbit", "root_locus",
           "simulate_control"]
