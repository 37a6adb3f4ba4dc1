"""The paper-5 studies stored in data/cache: a few points of each are recomputed here and
match; the chapter's set-ups. (That every study is stored for the current code is checked in
test_studies.py.)"""

import numpy as np

from walkerlab import control as C
from walkerbook.studies import ch04_discontinuity_control as paper5


def test_set_ups_find_the_chapter_motions():
    pr = paper5.printer()
    assert pr.stable.stable and pr.unstable.n_unstable == 1
    h20, h26 = paper5.hopper(20.0), paper5.hopper(26.5)
    assert h20.orbit.stable and h26.orbit.multipliers[0].real < -1


def test_points_of_the_stored_basins_are_recomputed():
    pb = paper5.run("paper5-printer-basins")
    pr = paper5.printer()
    law = C.place_multipliers(pr.cmap.linearise(pr.unstable), [0.3, -0.2], limit=0.02)
    grid = np.array(pb["controlled"]["limit 0.02"])
    n = grid.shape[0]
    for r, c in ((n // 2, n // 2), (0, 0), (n - 1, n // 3)):
        fresh = C.basin_of_attraction(pr.cmap, law, ("x", "v"), ([pb["x"][c]], [pb["v"][r]]),
                                      cycles=80, tol=1e-6, escape=10.0)
        assert bool(fresh.converged[0, 0]) == bool(grid[r, c])
    hb = paper5.run("paper5-hopper-basins")
    h26 = paper5.hopper(26.5)
    law = C.place_multipliers(h26.cmap.linearise(h26.orbit), [0.3, -0.2, 0.1], limit=0.01)
    grid = np.array(hb["controlled"]["limit 0.01"])
    r, c = grid.shape[0] // 2, grid.shape[1] // 2
    fresh = C.basin_of_attraction(h26.cmap, law, ("y", "v"), ([hb["y"][c]], [hb["v"][r]]),
                                  cycles=80, tol=1e-6, escape=1.0)
    assert bool(fresh.converged[0, 0]) == bool(grid[r, c]) and grid[r, c]
