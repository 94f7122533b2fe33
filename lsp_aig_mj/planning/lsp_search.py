"""The LSP expected-cost model over frontier orderings and its exact search.

Names follow the paper (Eq. 2, 3) and the lab's ``modules/lsp/lsp/core.py``
(``FState``, ``get_ordering_cost``). Each frontier ``i`` of
the search (a *subgoal*) carries

* ``D_i`` -- ``robot_dist``: travel robot -> frontier through known space;
* ``P_i`` -- ``prob_success`` (P_S): probability that the goal is reached
  through the frontier;
* ``S_i`` -- ``success_cost``: cost of reaching the goal once at the frontier,
  when it succeeds: ``Dg_i + R_S_i``, the optimistic goal distance through
  unknown space plus the learned extra success cost R_S (the caller sums them);
* ``E_i`` -- ``explore_cost``: cost of exploring behind the frontier and coming
  back when it fails: the learned R_E for LSP; LSP-AIG passes ``R_E_i - V_I_i``
  (V_I = value of information), which may be **negative**;
* ``F[i, j]`` -- ``frontier_dist``: travel frontier i -> frontier j through
  known space.

All costs share one unit (grid cells or metres, the caller's choice).

Cost of an ordering ``sigma = (s_1, ..., s_m)`` of distinct frontiers, unrolled
(the paper's Eq. 2, as ``FState`` accumulates it in ``modules/lsp/lsp/core.py``)::

    cost(sigma) = sum_k W_k * (d_k + P_{s_k} S_{s_k} + (1 - P_{s_k}) E_{s_k})
    W_1 = 1,  W_k = prod_{j<k} (1 - P_{s_j}),  d_1 = D_{s_1},  d_k = F[s_{k-1}, s_k]

A term whose weight is exactly 0 (it follows a frontier with P_S = 1) adds 0,
even when it is infinite; likewise ``P * S`` is 0 when ``P`` is 0 and ``S`` is
infinite, and ``(1 - P) * E`` is 0 when ``P`` is 1.

Residual probability: ``prod_i (1 - P_i)`` over all frontiers is the model's
probability that *no* frontier leads to the goal. The cost charges nothing for
that event -- it stops after the last frontier's exploration term -- so an
ordering's cost is the expected cost truncated there, not a full expected cost
to the goal. The lab's code renormalises P_S when ``sum P_S < 1``; this module
does **not** renormalise: it uses the probabilities as given.

Search. ``W`` depends only on the *set* visited before, so dynamic programming
is exact. :func:`best_ordering` runs it backwards over the remaining set:
``G(R, l)`` = the best cost-to-go, divided by the weight of the visited set,
standing at frontier ``l`` with the frontiers ``R`` still to visit::

    G({}, l)  = 0
    G(R, l)   = min_{m in R}  F[l, m] + c_m + (1 - P_m) G(R - {m}, m)
    c_m       = P_m S_m + (1 - P_m) E_m
    Q(a)      = D_a + c_a + (1 - P_a) G(all - {a}, a)

``Q(a)`` (the paper's Q of going to ``a`` first, then following the best
ordering of the rest) comes for every ``a`` from the same tables; the best
first action is ``argmin_a Q(a)`` (lowest index among exact ties). One compiled
loop fills ``G`` over the subsets as bit masks in increasing order (a subset's
smaller ones come first), O(2^n n^2) work, and no cost-bound pruning is used, so
the search stays exact when ``E`` is negative (where the lab's branch and bound is
not admissible).

Unreachable frontiers (infinite ``robot_dist``) should be removed by the
caller; :func:`best_ordering` leaves them out of the search anyway (they get
``Q = inf`` and do not appear in the ordering). Other infinities (an infinite
``F`` entry, an infinite ``S`` with ``P > 0``) are carried through as ``inf``
without NaNs, so a finite-cost first action is returned whenever one exists.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numba import njit

MAX_SEARCH_SIZE = 16
"""Largest number of frontiers :func:`best_ordering` accepts (the tables grow as 2^n n)."""

LSP_MAX_FRONTIERS = 12
"""At most this many frontiers enter the LSP search (``NUM_MAX_FRONTIERS`` of the lab's
``modules/lsp/lsp/planners/subgoal_planner.py``; its LSP-GNN planner,
``modules/lsp_gnn/lsp_gnn/planners.py``, uses 8)."""

NUM_NEAREST_KEPT = 2
""":func:`select_frontiers` keeps this many frontiers of smallest robot + goal distance."""

NUM_INFO_KEPT = 2
""":func:`select_frontiers` (with ``info_value``) keeps this many of largest positive
``V_I - R_E``: frontiers worth visiting for what they show (LSP-AIG)."""


@dataclass(frozen=True, eq=False)
class SearchResult:
    """Result of :func:`best_ordering`.

    ``first``: the frontier to go to now (index into the inputs); ``order``: the
    best ordering of the reachable frontiers (starts with ``first``); ``cost``:
    its expected cost (``= q_values[first]``); ``q_values``: ``(n,)`` Q of every
    frontier as the first action (``inf`` for left-out unreachable frontiers).
    """

    first: int
    order: tuple[int, ...]
    cost: float
    q_values: np.ndarray


def _safe_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a * b`` with ``0 * inf`` taken as 0 (``a`` finite, ``b`` never NaN)."""
    with np.errstate(invalid="ignore"):
        out = np.multiply(a, b)
    zero = np.broadcast_to(a == 0, out.shape)
    if zero.any():
        out = np.where(zero, 0.0, out)
    return out


def _as_inputs(
    robot_dist, frontier_dist, prob_success, success_cost, explore_cost
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Float arrays with checked shapes and values (no NaN, no -inf, P in [0, 1])."""
    D = np.asarray(robot_dist, dtype=float).reshape(-1)
    n = len(D)
    F = np.asarray(frontier_dist, dtype=float)
    P = np.asarray(prob_success, dtype=float).reshape(-1)
    S = np.asarray(success_cost, dtype=float).reshape(-1)
    E = np.asarray(explore_cost, dtype=float).reshape(-1)
    if F.shape != (n, n):
        raise ValueError(f"frontier_dist must have shape ({n}, {n}), got {F.shape}")
    for name, arr in (("prob_success", P), ("success_cost", S), ("explore_cost", E)):
        if arr.shape != (n,):
            raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    for name, arr in (
        ("robot_dist", D),
        ("frontier_dist", F),
        ("prob_success", P),
        ("success_cost", S),
        ("explore_cost", E),
    ):
        if np.isnan(arr).any() or (arr == -np.inf).any():
            raise ValueError(f"{name} must not contain NaN or -inf")
    if ((P < 0) | (P > 1)).any():
        raise ValueError("prob_success must lie in [0, 1]")
    return D, F, P, S, E


def _local_costs(P: np.ndarray, S: np.ndarray, E: np.ndarray) -> np.ndarray:
    """``c_i = P_i S_i + (1 - P_i) E_i`` with ``0 * inf = 0``."""
    return _safe_mul(P, S) + _safe_mul(1.0 - P, E)


def ordering_cost(
    order, robot_dist, frontier_dist, prob_success, success_cost, explore_cost
) -> float:
    """Expected cost of visiting the frontiers in ``order`` (the unrolled formula above).

    ``order`` lists distinct frontier indices (all of them, or a subset). Terms
    after a frontier with P_S = 1 have weight 0 and add nothing.
    """
    D, F, P, S, E = _as_inputs(robot_dist, frontier_dist, prob_success, success_cost, explore_cost)
    order = [int(i) for i in order]
    n = len(D)
    if len(set(order)) != len(order) or any(i < 0 or i >= n for i in order):
        raise ValueError(f"order must list distinct indices in [0, {n}), got {order}")
    c = _local_costs(P, S, E)
    total, weight, prev = 0.0, 1.0, None
    for i in order:
        if weight == 0.0:
            break
        travel = D[i] if prev is None else F[prev, i]
        total += weight * (float(travel) + float(c[i]))
        weight *= 1.0 - float(P[i])
        prev = i
    return float(total)


@njit(cache=True)
def _cost_to_go(F, P, c):
    """``G`` ``(2^n, n)`` with ``G[R, l] = G(R, l)`` (``R`` a bit mask) for every subset of
    1 to ``n - 1`` frontiers and frontier ``l``; rows with ``l`` in ``R`` are computed too
    but meaningless. Masks in increasing order: ``R - {m}`` comes before ``R``.

    ``G(R, l) = min over m in R of c_m + (1 - P_m) G(R - {m}, m) + F[l, m]``, with
    nothing after a frontier of ``P_m = 1`` (``0 * inf = 0``); the sums in numpy's order
    (the vectorised form this replaces), so the costs are the same to the bit.
    """
    n = P.shape[0]
    G = np.zeros((1 << n, n))
    FT = np.ascontiguousarray(F.T)  # FT[m, l] = F[l, m]
    full = (1 << n) - 1
    for R in range(1, full):
        row = G[R]
        row[:] = np.inf
        for m in range(n):
            if not (R >> m) & 1:
                continue
            after = 0.0 if P[m] == 1.0 else G[R ^ (1 << m), m]
            v = (c[m] + (1.0 - P[m]) * after) + 0.0
            for l in range(n):
                row[l] = min(row[l], v + FT[m, l])
    return G


@njit(cache=True)
def _first_and_order(D, F, P, c, G):
    """Each frontier's Q as the first (``D + c + (1 - P) G(rest, i)``, ``0 * inf = 0``), and
    the ordering that follows the least one by the argmin of the same recursion (the
    first on a tie); the sums in numpy's order, as :func:`_cost_to_go`'s."""
    n = D.shape[0]
    full = (1 << n) - 1
    q = np.empty(n)
    for i in range(n):
        w = 1.0 - P[i]
        tail = 0.0 if w == 0 else w * G[full ^ (1 << i), i]
        q[i] = (D[i] + c[i]) + tail
    first = np.argmin(q)
    order = np.empty(n, np.int64)
    order[0] = first
    remaining, last = full ^ (1 << first), first
    for k in range(1, n):
        best, pick = np.inf, -1
        for m in range(n):
            if not (remaining >> m) & 1:
                continue
            w = 1.0 - P[m]
            after = 0.0 if w == 0 else G[remaining ^ (1 << m), m]
            step = (F[last, m] + c[m]) + w * after
            if pick < 0 or step < best:
                best, pick = step, m
        order[k] = pick
        remaining ^= 1 << pick
        last = pick
    return q, order


def _search(D, F, P, S, E) -> SearchResult:
    """Exact search on validated arrays with every ``D`` finite."""
    c = _local_costs(P, S, E)
    F = np.ascontiguousarray(F)
    q, order = _first_and_order(D, F, P, c, _cost_to_go(F, P, c))
    first = int(order[0])
    return SearchResult(first=first, order=tuple(order.tolist()), cost=float(q[first]),
                        q_values=q)


def best_ordering(
    robot_dist, frontier_dist, prob_success, success_cost, explore_cost
) -> SearchResult:
    """Exact minimum-cost ordering of the frontiers (DP over subsets, see the module doc).

    Arrays: ``robot_dist``, ``prob_success``, ``success_cost``, ``explore_cost``
    ``(n,)``; ``frontier_dist`` ``(n, n)``. Frontiers with infinite
    ``robot_dist`` are left out of the search (``q_values`` inf, not in
    ``order``). Raises ``ValueError`` when ``n == 0``, when no frontier is
    reachable, when ``n > MAX_SEARCH_SIZE``, or on bad shapes / values.
    """
    D, F, P, S, E = _as_inputs(robot_dist, frontier_dist, prob_success, success_cost, explore_cost)
    n = len(D)
    if n == 0:
        raise ValueError("best_ordering needs at least one frontier")
    if n > MAX_SEARCH_SIZE:
        raise ValueError(f"best_ordering handles at most {MAX_SEARCH_SIZE} frontiers, got {n}")
    reachable = np.flatnonzero(np.isfinite(D))
    if len(reachable) == 0:
        raise ValueError("no frontier is reachable (every robot_dist is inf)")
    if len(reachable) == n:
        return _search(D, F, P, S, E)
    sub = _search(
        D[reachable], F[np.ix_(reachable, reachable)], P[reachable], S[reachable], E[reachable]
    )
    q = np.full(n, np.inf)
    q[reachable] = sub.q_values
    return SearchResult(
        first=int(reachable[sub.first]),
        order=tuple(int(reachable[i]) for i in sub.order),
        cost=sub.cost,
        q_values=q,
    )


def q_values(robot_dist, frontier_dist, prob_success, success_cost, explore_cost) -> np.ndarray:
    """``(n,)`` Q(a): expected cost of going to ``a`` first, then the best ordering of the rest.

    Same tables as :func:`best_ordering` (whose ``q_values`` field this is).
    """
    return best_ordering(
        robot_dist, frontier_dist, prob_success, success_cost, explore_cost
    ).q_values


def select_frontiers(
    robot_dist, goal_dist, prob_success, max_frontiers: int, info_value=None
) -> np.ndarray:
    """Indices (ascending) of the frontiers that enter the search (the lab's rule,
    ``get_top_n_frontiers`` in ``modules/lsp/lsp/core.py``, plus LSP-AIG's V_I rule).

    Keeps the ``NUM_NEAREST_KEPT`` (2) frontiers with the smallest
    ``robot_dist + goal_dist``, then (given ``info_value``, LSP-AIG's ``V_I -
    R_E``) up to ``NUM_INFO_KEPT`` (2) with the largest positive ``info_value``,
    then fills up to ``max_frontiers`` with the highest ``prob_success``; ties go
    to the lower index. All frontiers when there are at most ``max_frontiers``.
    Remove unreachable frontiers first. Without the ``info_value`` rule a map
    room (P_S 0, far) would never enter the search, whatever its V_I.
    """
    D = np.asarray(robot_dist, dtype=float).reshape(-1)
    Dg = np.asarray(goal_dist, dtype=float).reshape(-1)
    P = np.asarray(prob_success, dtype=float).reshape(-1)
    n = len(D)
    info = np.zeros(n) if info_value is None else np.asarray(info_value, float).reshape(-1)
    if Dg.shape != (n,) or P.shape != (n,) or info.shape != (n,):
        raise ValueError("robot_dist, goal_dist, prob_success and info_value: one length")
    max_frontiers = int(max_frontiers)
    if max_frontiers < 0:
        raise ValueError("max_frontiers must be >= 0")
    if n <= max_frontiers:
        return np.arange(n, dtype=np.int64)
    chosen = np.zeros(n, dtype=bool)
    chosen[np.argsort(D + Dg, kind="stable")[: min(NUM_NEAREST_KEPT, max_frontiers)]] = True
    if info_value is not None:
        by_info = [i for i in np.argsort(-info, kind="stable") if info[i] > 0 and not chosen[i]]
        room = max(0, min(NUM_INFO_KEPT, max_frontiers - int(chosen.sum())))
        chosen[by_info[:room]] = True
    by_prob = np.argsort(-P, kind="stable")
    extra = by_prob[~chosen[by_prob]][: max_frontiers - int(chosen.sum())]
    chosen[extra] = True
    return np.flatnonzero(chosen).astype(np.int64)


def random_instance(
    n: int, rng: np.random.Generator, negative_explore: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A random search instance (points in a 100 x 100 square; tests and timing).

    Returns ``(robot_dist, frontier_dist, prob_success, success_cost,
    explore_cost)``; with ``negative_explore`` the exploration costs are
    ``R_E - V_I`` with V_I large enough to make some of them negative.
    """
    points = rng.uniform(0.0, 100.0, size=(n, 2))
    robot = rng.uniform(0.0, 100.0, size=2)
    D = np.linalg.norm(points - robot, axis=1)
    F = np.linalg.norm(points[:, None] - points[None], axis=2)
    P = rng.uniform(0.0, 1.0, size=n) ** 2
    S = rng.uniform(10.0, 200.0, size=n)
    E = rng.uniform(0.0, 100.0, size=n)
    if negative_explore:
        E = E - rng.uniform(0.0, 150.0, size=n)
    return D, F, P, S, E


def search_timing_ms(n: int, repeats: int = 50) -> float:
    """Median wall time (ms) of :func:`best_ordering` on a seeded random instance of size ``n``.

    The per-``n`` tables are built (and the call warmed up) before timing.
    """
    inputs = random_instance(int(n), np.random.default_rng(12345))
    best_ordering(*inputs)
    times = []
    for _ in range(max(int(repeats), 1)):
        start = time.perf_counter()
        best_ordering(*inputs)
        times.append(time.perf_counter() - start)
    return float(np.median(times) * 1e3)
