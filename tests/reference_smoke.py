#!/usr/bin/python3
"""Coarse checks of the FEniCSx reference (scripts/reference/solve.py), small enough for a 2-core CI
machine (well under 2 minutes including the JIT compilation of the forms).

1. Linear limit: ``scripts/reference/scenes/linear_small_amplitude.toml`` at ``--h-factor 2``
   (8 × 6 Q2 elements) gives μ within 1 % of ``(k h)² Im E*(kv)/(4 p0)`` (DESIGN.md §3), the
   prediction recomputed here from the scene by ``scripts/reference/analytic.py``.
2. Parallel consistency: ``scripts/reference/scenes/ci_coarse.toml`` (augmented Lagrangian, 8 × 6
   Q2 elements) gives the same μ serially and under ``mpirun -n 2`` (relative difference ≤ 1e-8),
   and a positive μ with partial contact.

Run: ``/usr/bin/python3 tests/reference_smoke.py`` (or under pytest).
"""

import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOLVE = os.path.join(ROOT, "scripts", "reference", "solve.py")
SCENES = os.path.join(ROOT, "scripts", "reference", "scenes")
sys.path.insert(0, os.path.join(ROOT, "scripts", "reference"))

from scene import load_scene  # noqa: E402
import analytic  # noqa: E402


def solve(scene, out, *args, ranks=1):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = (["mpirun", "-n", str(ranks)] if ranks > 1 else []) + \
        ["/usr/bin/python3", SOLVE, scene, "--out", out, "--quiet", *args]
    subprocess.run(cmd, check=True, env=env, cwd=ROOT)
    with open(os.path.join(out, "result.json")) as fh:
        return json.load(fh)


def test_linear_limit():
    scene = os.path.join(SCENES, "linear_small_amplitude.toml")
    expected = analytic.predictions(load_scene(scene))["mu_linear"]
    assert expected is not None, "the linear scene must be in full contact"
    with tempfile.TemporaryDirectory() as out:
        r = solve(scene, out, "--h-factor", "2")
    mu = r["mu"]["mean"]
    rel = (mu - expected) / expected
    print(f"linear limit: mu = {mu:.6g}, analytic {expected:.6g}, rel. diff {rel:+.3%}, "
          f"{r['solver']['dofs']} DOFs, {r['timing']['wall_s']:.1f} s")
    assert abs(rel) <= 0.01, f"mu = {mu} differs from the analytic {expected} by {rel:+.3%}"
    assert r["mu"]["steady"] is True


def test_serial_equals_two_ranks():
    scene = os.path.join(SCENES, "ci_coarse.toml")
    with tempfile.TemporaryDirectory() as out1, tempfile.TemporaryDirectory() as out2:
        r1 = solve(scene, out1)
        r2 = solve(scene, out2, ranks=2)
    m1, m2 = r1["mu"]["mean"], r2["mu"]["mean"]
    rel = abs(m1 - m2) / abs(m1)
    frac = r1["contact"]["fraction"]
    print(f"ci_coarse: mu = {m1:.8g} serial ({r1['timing']['wall_s']:.1f} s), {m2:.8g} on 2 ranks "
          f"({r2['timing']['wall_s']:.1f} s), rel. diff {rel:.1e}, contact fraction {frac:.3f}")
    assert m1 > 0
    assert 0 < frac < 1, f"expected partial contact, found contact fraction {frac}"
    assert r2["solver"]["ranks"] == 2
    assert rel <= 1e-8, f"serial {m1} and 2-rank {m2} differ by {rel:.2e}"


if __name__ == "__main__":
    import traceback
    passed = failed = 0
    for test in (test_linear_limit, test_serial_equals_two_ranks):
        try:
            test()
            passed += 1
        except Exception:  # noqa: BLE001 - report every failing check, then fail
            traceback.print_exc()
            failed += 1
    print(f"reference: {passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)
