"""Model factories: each returns a :class:`~walkerlab.HybridSystem`.

- :func:`simplest_walker`: Garcia et al. (1998), the validation walker;
- :func:`bouncing_ball`: a ball on a vibrating table, an impacting system with analytic
  period-1 orbits and multipliers.
"""

from .bouncing_ball import bouncing_ball, impact_map_jacobian, period_one_orbits
from .garcia import GARCIA_FIXED_POINT_0009, simplest_walker

__all__ = ["GARCIA_FIXED_POINT_0009", "bouncing_ball", "impact_map_jacobian",
           "period_one_orbits", "simplest_walker"]
