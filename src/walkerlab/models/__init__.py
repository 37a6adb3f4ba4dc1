"""Model factories: each returns a :class:`~walkerlab.HybridSystem`.

- :func:`simplest_walker`: Garcia et al. (1998), the validation walker;
- :func:`bouncing_ball`: a ball on a vibrating table, an impacting system with analytic
  period-1 orbits and multipliers;
- :func:`van_der_pol_impact`: a forced van der Pol oscillator with an impact wall, whose
  quasiperiodic attractor grazes the wall (papers 3 and 4);
- :func:`braille_printer`: a driven print hammer against a movable platen (paper 5);
- :func:`hopping_robot`: a body and a foot on a driven leg spring, hopping on the ground
  (paper 5);
- :func:`stick_slip_oscillator`: a block on a spring dragged by a belt, the validation model
  of the dry-friction law (:mod:`walkerlab.mechanics.friction`), with an exact stick–slip
  cycle (:func:`stick_slip_cycle`);
- :func:`thesis_example2`, :func:`conjugated_example2`: maps (not flows) with known centre
  manifolds (thesis Example 2).
"""

from .bouncing_ball import bouncing_ball, impact_map_jacobian, period_one_orbits
from .braille_printer import braille_printer
from .example_maps import conjugated_example2, thesis_example2
from .garcia import GARCIA_FIXED_POINT_0009, simplest_walker
from .hopping_robot import hopping_contact, hopping_robot
from .impact_oscillator import van_der_pol_impact
from .stick_slip import (StickSlipCycle, belt_force, stick_slip_cycle,
                                    stick_slip_oscillator)

__all__ = ["GARCIA_FIXED_POINT_0009", "StickSlipCycle", "belt_force", "bouncing_ball",
           "braille_printer", "conjugated_example2", "hopping_contact", "hopping_robot",
           "impact_map_jacobian", "period_one_orbits", "simplest_walker", "stick_slip_cycle",
           "stick_slip_oscillator", "thesis_example2", "van_der_pol_impact"]
