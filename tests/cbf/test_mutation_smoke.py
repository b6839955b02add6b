"""The mutation smoke set: hand-written mutants of the safety rows that the tests must kill.

``make mutation`` (mutmut, ``tools/mutation.py``) is the full mutation run; it takes long
and does not mutate decorated functions, so the numba kernels the composite rows are
built on are outside it.  This file keeps the most important mutants in ``make test``:
each one edits one line of one function (its source, recompiled in the module's
namespace; a numba kernel is recompiled with the kernels that inline it), and the check it
names must then fail.  The checks are the suite's own tests, called as they are, so a
test that stops catching its mutant fails here.

The mutants are the bugs these rows exist to prevent: a wrong gradient on each branch of
the composite rows (the issue's ``g = 1.1 * G / tot`` first), a wrong sign, a known-free
rule that frees too much, a pruning bound that is too small, a one-step bound that is too
optimistic, a buffer dropped from the QP's rows, a fallback that does not brake.
"""

from __future__ import annotations

import importlib
import inspect
import sys
import textwrap
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest

from tests.cbf import (
    test_barrier_values,
    test_branches,
    test_environment_math,
    test_filter,
    test_unknown_space,
)

pytestmark = pytest.mark.mutation_smoke

US = "kinova_splat.cbf.barriers.unknown_space"
ENV = "kinova_splat.cbf.barriers.environment"
IDX = "kinova_splat.cbf.spatial_index"
OCC = "kinova_splat.splat.mapping.occupancy"


@dataclass(frozen=True)
class Mutant:
    name: str
    module: str
    target: str  # "function" or "Class.method" in ``module``
    old: str  # a fragment that occurs exactly once in the target's source
    new: str
    check: Callable[[dict], None]  # must fail on the mutant (gets the fixtures)
    # numba kernels of ``module`` that inline the target: recompiled against it
    inlined_by: tuple[str, ...] = ()


def _apply(monkeypatch, m: Mutant) -> None:
    mod = importlib.import_module(m.module)
    owner, _, attr = m.target.rpartition(".")
    holder = getattr(mod, owner) if owner else mod
    fn = inspect.getattr_static(holder, attr)
    py = getattr(fn, "py_func", fn)
    src = textwrap.dedent(inspect.getsource(py))
    assert src.count(m.old) == 1, f"{m.name}: {m.old!r} occurs {src.count(m.old)} times"
    jit = hasattr(fn, "py_func")
    ns = dict(mod.__dict__)

    def compile_into(source: str, label: str) -> None:
        if jit:  # code compiled from a string has no file for numba's cache
            source = source.replace("cache=True", "cache=False")
        exec(compile(source, f"<mutant {label}>", "exec"), ns)

    compile_into(src.replace(m.old, m.new), m.name)
    swaps = {id(fn): ns[attr]}
    for dep in m.inlined_by:
        old_dep = getattr(mod, dep)
        compile_into(textwrap.dedent(inspect.getsource(old_dep.py_func)), dep)
        swaps[id(old_dep)] = ns[dep]
    monkeypatch.setattr(holder, attr, ns[attr])
    # every module that imported one of them by name (``from module import name``), the
    # test modules included, sees the mutant too
    for other in list(sys.modules.values()):
        for key, val in list(getattr(other, "__dict__", {}).items()):
            if id(val) in swaps and not isinstance(val, type):
                monkeypatch.setattr(other, key, swaps[id(val)])


def _fails(check: Callable[[dict], None], fixtures: dict) -> BaseException | None:
    # pytest explains a failing comparison in the (rewritten) test module with a diff of
    # its operands; for the large sets some checks compare that diff takes minutes, and
    # the kill needs only the failure, so the explanation hook is off while a check runs
    from _pytest.assertion import util

    hook, util._reprcompare = util._reprcompare, None
    try:
        check(fixtures)
    except (AssertionError, FloatingPointError, ValueError, np.linalg.LinAlgError) as exc:
        return exc
    finally:
        util._reprcompare = hook
    return None


MUTANTS = (
    Mutant(
        "unknown space: soft-min gradient 10 % too large (the issue's mutant)",
        US,
        "UnknownSpaceBarrier.compute",
        "g = G / tot",
        "g = 1.1 * G / tot",
        lambda f: test_branches.test_unknown_space_softmin_branch(f["robot"], 0),
    ),
    Mutant(
        "unknown space: inside branch gradient points inward",
        US,
        "UnknownSpaceBarrier.compute",
        "g[k[j]] = (c[j] - P[k[j]]) / max(d[j], 1e-12)",
        "g[k[j]] = (P[k[j]] - c[j]) / max(d[j], 1e-12)",
        lambda f: test_branches.test_unknown_space_inside_branch(f["robot"]),
    ),
    Mutant(
        "unknown space: inside clearance forgets the cell ball",
        US,
        "UnknownSpaceBarrier.compute",
        "rho_in = -d - self.radii[k] - SQRT3_2 * cells.voxel",
        "rho_in = -d - self.radii[k]",
        lambda f: (
            test_branches.test_unknown_space_inside_branch(f["robot"])
            or test_barrier_values.test_values_equal_compute(f["robot"], 0.25)
        ),
    ),
    Mutant(
        "unknown space: pruning error not subtracted",
        US,
        "UnknownSpaceBarrier.compute",
        "h = U - np.log(tot) / self.beta - self.prune_error",
        "h = U - np.log(tot) / self.beta",
        lambda f: (
            test_unknown_space.test_pruning_error_bound_on_random_grids(f["robot"], 0)
            or test_barrier_values.test_values_equal_compute(f["robot"], 0.6)
        ),
    ),
    Mutant(
        "known-free rule: a voxel below a tilted plane judged by its centre",
        US,
        "obstacle_mask",
        "+ 0.5 * v * float(np.abs(n).sum())",
        "+ 0.0 * v * float(np.abs(n).sum())",
        lambda f: test_unknown_space.test_cells_below_a_known_plane_are_not_obstacles(f["robot"]),
    ),
    Mutant(
        "known-free rule: the start volume frees voxels only partly inside a sphere",
        OCC,
        "OccupancyGrid.mark_free_spheres",
        'half = 0.5 * self.voxel if cover == "inside" else 0.0',
        'half = 0.25 * self.voxel if cover == "inside" else 0.0',
        lambda f: test_unknown_space.test_start_volume_is_not_an_obstacle(f["robot"]),
    ),
    Mutant(
        "boundary cells: the interior test skips the z faces",
        US,
        "obstacle_cells",
        "for axis in range(3):",
        "for axis in range(2):",
        lambda f: test_unknown_space.test_value_and_min_rho_vs_brute_force(f["robot"], 0),
    ),
    Mutant(
        "environment: composite gradient 10 % too large",
        ENV,
        "EnvironmentBarrier.compute",
        "g = G / tot  # [S, 3]",
        "g = 1.1 * G / tot  # [S, 3]",
        lambda f: test_branches.test_environment_grid_branches(
            f["robot"], f["near_map"], "composite", "composite"
        ),
    ),
    Mutant(
        "environment kernel: pair gradient not normalised by the distance",
        IDX,
        "_box_sums",
        "w = e / d",
        "w = e",
        lambda f: test_branches.test_environment_grid_branches(
            f["robot"], f["near_map"], "composite", "composite"
        ),
        inlined_by=("_composite_kernel", "_accumulate_kernel"),
    ),
    Mutant(
        "environment kernel: the cut keeps a pair only below the threshold minus 1 cm",
        IDX,
        "_box_sums",
        "if rho <= thr:",
        "if rho <= thr - 0.01:",
        lambda f: test_environment_math.test_the_cut_sums_exactly_the_pairs_within_delta(
            f["robot"], 0
        ),
        inlined_by=("_composite_kernel", "_accumulate_kernel"),
    ),
    Mutant(
        "pruning bound: half of the pruned mass",
        ENV,
        "prune_bound",
        "np.log1p(n_far * np.exp(-beta * delta)) / beta",
        "np.log1p(0.5 * n_far * np.exp(-beta * delta)) / beta",
        lambda f: test_environment_math.test_prune_delta_inverts_bound(),
    ),
    Mutant(
        "one-step bound: the soft-min scale bound ignores β's growth",
        ENV,
        "_g_softmin",
        "acc += np.exp(log_s[i] + beta * x * lam[i] - top)",
        "acc += np.exp(log_s[i] + x * lam[i] - top)",
        lambda f: (
            test_environment_math.test_softmin_scale_bound_reduces_to_the_single_lipschitz_bound()
        ),
        inlined_by=("_softmin_scale_kernel",),
    ),
    Mutant(
        "QP rows: the sampled-data buffer dropped",
        "kinova_splat.cbf.barrier",
        "Barrier.rows",
        "b = -self.alpha(v.h - self.buffer)",
        "b = -self.alpha(v.h)",
        lambda f: check_buffer_rows(f["robot"]),
    ),
    Mutant(
        "fallback: the infeasible QP inside the safe set does not brake",
        "kinova_splat.cbf.filter",
        "SafetyFilter._fallback",
        "u = np.zeros(self.robot.nu) if brake is None",
        "u = np.ones(self.robot.nu) if brake is None",
        lambda f: test_filter.test_infeasible_qp_inside_the_safe_set_brakes(
            f["robot"], f["caplog"]
        ),
    ),
)


def check_buffer_rows(robot):
    """A row of a barrier with a buffer asks ``ḣ ≥ −α(h − buffer)``: at ``h = buffer`` the
    row forbids any decrease."""
    from kinova_splat.cbf.barriers.self_collision import SelfCollisionBarrier
    from tests.cbf.helpers import ctx_at

    bar = SelfCollisionBarrier(robot, buffer=0.005)
    rows, v = bar.rows(ctx_at(robot, robot.configuration("home")))
    np.testing.assert_allclose(rows.b, -bar.alpha(v.h - 0.005))
    assert np.all(rows.b > -bar.alpha(v.h))


@pytest.mark.parametrize("m", MUTANTS, ids=[m.name for m in MUTANTS])
def test_mutant_is_killed(m, fixtures, monkeypatch, caplog):
    _apply(monkeypatch, m)
    exc = _fails(m.check, {**fixtures, "caplog": caplog})
    assert exc is not None, f"mutant survived: {m.name}"


@pytest.fixture(scope="module")
def fixtures(robot):
    return {"robot": robot, "near_map": test_branches.make_near_map()}


def test_the_checks_pass_on_the_real_code(fixtures, caplog):
    """Every check passes unmutated (a check that always fails would kill every mutant)."""
    for m in MUTANTS:
        assert _fails(m.check, {**fixtures, "caplog": caplog}) is None, m.name
