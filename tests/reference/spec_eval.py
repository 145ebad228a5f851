#!/usr/bin/env python3
"""An independent reference evaluator of nartplan's objective, written only
from SPEC.md (sections 1-10, 13, 14) and FORMATS.md, in f64.

    python3 tests/reference/spec_eval.py MISSION.toml PLAN.json [--nartplan BIN]

prints the reference metrics as JSON; with --nartplan it also runs
`BIN eval MISSION PLAN --json`, compares, and exits 1 on a mismatch.

Standard library only (math, json, tomllib, subprocess). Nothing here was
taken from the core's evaluator, reward, VoM or radio code: every rule is
SPEC's, and each place where SPEC left a choice is marked `GUESS:` (the
list is in tests/reference/README.md).
"""

import json
import math
import subprocess
import sys
import tomllib

# ---------------------------------------------------------------------------
# Use cases (SPEC 14): w1, w2, role-based, global rendezvous, distance-only
# links, which agents are relays.
# ---------------------------------------------------------------------------

USE_CASES = {
    "baseline-a": dict(w1=0.0, w2=0.0, role_based=False, rendezvous=False, distance=False, relays=()),
    "baseline-b": dict(w1=0.0, w2=0.0, role_based=False, rendezvous=True, distance=True, relays=()),
    "baseline-c": dict(w1=0.0, w2=0.0, role_based=False, rendezvous=True, distance=False, relays=()),
    "mug": dict(w1=1.0, w2=0.0, role_based=False, rendezvous=False, distance=False, relays=("uav",)),
    "s-ee": dict(w1=0.0, w2=1.0, role_based=False, rendezvous=False, distance=False, relays=("static-ee",)),
    "m-ee1": dict(w1=0.3, w2=0.7, role_based=False, rendezvous=False, distance=False,
                  relays=("uav", "mobile-ee")),
    "m-ee2": dict(w1=0.3, w2=0.7, role_based=True, rendezvous=False, distance=False,
                  relays=("uav", "mobile-ee")),
}

# The paper's IEEE 802.11g radio (SPEC 6): the only built-in profile whose
# values SPEC gives. Other profiles are out of scope (their values live in
# the core's radio code, which this file must not read).
PROFILE_80211G = dict(
    tx_power_dbm=20.0, tx_gain_dbi=0.0, rx_gain_dbi=0.0, frequency_hz=2.4e9,
    sensitivity_dbm=-73.0, path_loss_exponent=2.0, reference_distance_m=1.0,
    system_loss_db=0.0, fade_margin_db=0.0, shadowing_sigma_db=0.0,
    link_probability=0.5, reference_loss_db=None, speed_of_light=3.0e8,
    csi_k=0.4, csi_eps=1e-6,
)

# Directions of a move (dx, dy), counter-clockwise from +x: index * 45 deg.
DIRS = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)]


class OutOfScope(Exception):
    """A mission this reference does not evaluate (e.g. an unknown radio profile)."""


class Invalid(Exception):
    """A mission or plan that SPEC says is invalid."""


def normal_quantile(p):
    """The standard normal quantile z(p), by bisection on the CDF (math.erf)."""
    if not 0.0 < p < 1.0:
        raise Invalid(f"link_probability {p} is not in (0, 1)")
    lo, hi = -40.0, 40.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if 0.5 * (1.0 + math.erf(mid / math.sqrt(2.0))) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


# ---------------------------------------------------------------------------
# Mission (FORMATS: mission file; SPEC 2, 3)
# ---------------------------------------------------------------------------

class Mission:
    pass


def rows_top_down(rows, w, h, what):
    if len(rows) != h:
        raise Invalid(f"{what}: {len(rows)} rows for height {h}")
    out = [None] * (w * h)
    for r, row in enumerate(rows):
        y = h - 1 - r
        if len(row) != w:
            raise Invalid(f"{what}: row {r} has {len(row)} values for width {w}")
        for x, v in enumerate(row):
            out[y * w + x] = v
    return out


def load_mission(path):
    with open(path, "rb") as f:
        t = tomllib.load(f)
    m = Mission()
    g = t["grid"]
    m.W, m.H = int(g["width"]), int(g["height"])
    m.cell_m = float(g.get("cell_m", 200.0))
    m.dz = float(g.get("altitude_step_m", 2.0))
    n = m.W * m.H
    if "valid" in g:
        m.valid = [ch == "." for ch in rows_top_down([list(r) for r in g["valid"]], m.W, m.H, "valid")]
    else:
        m.valid = [True] * n
    m.n_valid = sum(m.valid)
    m.aoi = [tuple(v) for v in g.get("aoi", [])]

    # POC (SPEC 2; FORMATS [poc]). Invalid cells hold 0.
    p = t.get("poc", {"kind": "uniform", "total": 0.648})
    kind = p["kind"]
    if kind == "uniform":
        each = float(p["total"]) / m.n_valid
        m.poc = [each if m.valid[c] else 0.0 for c in range(n)]
    elif kind == "table":
        vals = rows_top_down(p["values"], m.W, m.H, "poc.values")
        m.poc = [float(vals[c]) if m.valid[c] else 0.0 for c in range(n)]
        if "total" in p:
            s = sum(m.poc)
            m.poc = [v * float(p["total"]) / s for v in m.poc]
    elif kind == "gaussian-mixture":
        # GUESS: each component is the normalised isotropic 2-D density
        # weight / (2 pi sigma^2) exp(-r^2 / (2 sigma^2)), r in cells, the
        # centre of cell (x, y) at (x, y) (README); the map is then scaled to
        # `total` over the valid cells.
        vals = []
        for c in range(n):
            x, y = c % m.W, c // m.W
            d = 0.0
            if m.valid[c]:
                for comp in p["components"]:
                    sg = float(comp["sigma"])
                    r2 = (x - float(comp["x"])) ** 2 + (y - float(comp["y"])) ** 2
                    d += float(comp["weight"]) * math.exp(-r2 / (2 * sg * sg)) / (2 * math.pi * sg * sg)
            vals.append(d)
        s = sum(vals)
        m.poc = [v * float(p["total"]) / s for v in vals]
    else:
        raise Invalid(f"poc.kind {kind}")

    m.pod = float(t.get("sensor", {}).get("pod", 0.63))
    e = t.get("energy", {})
    m.budget = float(e.get("budget", 2000.0))
    m.per_metre = float(e.get("per_metre", 0.1164))
    m.per_degree = float(e.get("per_degree", 0.0173))

    coop = t.get("cooperation", {})
    m.use_case = coop.get("use_case", "baseline-a")
    if m.use_case not in USE_CASES:
        raise Invalid(f"use case {m.use_case}")
    uc = USE_CASES[m.use_case]
    m.w1 = float(coop.get("w1", uc["w1"]))
    m.w2 = float(coop.get("w2", uc["w2"]))
    m.role_based = bool(coop.get("role_based", uc["role_based"]))
    m.reward = coop.get("reward", "both")
    m.n_meetings = int(coop.get("n_meetings", 4))
    m.t_sys = float(coop.get("t_sys", 1.0))
    m.discount = float(coop.get("discount", 0.01))
    m.rendezvous = uc["rendezvous"]
    m.relay_kinds = uc["relays"]

    r = t.get("radio", {})
    prof = r.get("profile", "802.11g")
    if prof != "802.11g":
        raise OutOfScope(f"radio profile {prof!r}: SPEC gives only the 802.11g values")
    rp = dict(PROFILE_80211G)
    for k in rp:
        if k in r:
            rp[k] = float(r[k])
    mode = r.get("mode", "distance" if uc["distance"] else "radio")
    m.distance_mode = mode == "distance"
    m.range_m = float(r.get("range_m", 10.0))
    m.radio = rp
    m.csi_k, m.csi_eps = rp["csi_k"], rp["csi_eps"]
    # Link budget constants (SPEC 6.2): everything but the distance term.
    lam = rp["speed_of_light"] / rp["frequency_hz"]
    d0 = rp["reference_distance_m"]
    pl0 = rp["reference_loss_db"]
    if pl0 is None:
        pl0 = 20.0 * math.log10(4.0 * math.pi * d0 / lam)
    # GUESS: the shadowing fade margin z(p) * sigma is added to the explicit
    # fade_margin_db (FORMATS: "adds a fade margin").
    fade = rp["fade_margin_db"]
    if rp["shadowing_sigma_db"] != 0.0:
        fade += normal_quantile(rp["link_probability"]) * rp["shadowing_sigma_db"]
    m.erp0 = rp["tx_power_dbm"] + rp["tx_gain_dbi"] + rp["rx_gain_dbi"] - pl0 - rp["system_loss_db"] - fade
    m.d0 = d0
    m.n_exp = rp["path_loss_exponent"]
    m.c_min = rp["sensitivity_dbm"]

    m.agents = []
    for a in t.get("agent", []):
        k = a["kind"]
        ag = {"kind": k}
        if k == "uav":
            ag["start"] = tuple(a["start"]) if "start" in a else None
        elif k == "static-ee":
            ag["cell"] = tuple(a["cell"])
        elif k == "mobile-ee":
            pass
        else:
            raise Invalid(f"agent kind {k}")
        m.agents.append(ag)
    return m


def cell_of(m, xy):
    x, y = xy
    if not (0 <= x < m.W and 0 <= y < m.H):
        raise Invalid(f"cell {xy} off the grid")
    return y * m.W + x


def centre(m, c):
    return ((c % m.W + 0.5) * m.cell_m, (c // m.W + 0.5) * m.cell_m)


# ---------------------------------------------------------------------------
# Energy (SPEC 4)
# ---------------------------------------------------------------------------

def path_energy(m, cells):
    """Summed energy of a path's moves (f64); raises Invalid on a bad path."""
    return sum(move_energies(m, cells))


def move_energies(m, cells):
    """The energy of each move of a path (f64, SPEC 4): move k goes from
    cells[k] to cells[k + 1], its turn from move k - 1's heading."""
    out = []
    prev = None
    for a, b in zip(cells, cells[1:]):
        dx, dy = b % m.W - a % m.W, b // m.W - a // m.W
        if (dx, dy) == (0, 0) or abs(dx) > 1 or abs(dy) > 1:
            raise Invalid(f"cells {a} and {b} are not adjacent")
        d = DIRS.index((dx, dy))
        dist = m.cell_m * (math.sqrt(2.0) if dx and dy else 1.0)
        turn = 0.0
        if prev is not None:
            k = abs(d - prev) % 8
            turn = 45.0 * min(k, 8 - k)
        out.append(m.per_metre * dist + m.per_degree * turn)
        prev = d
    return out


# ---------------------------------------------------------------------------
# The mobile entity's route (SPEC 10)
# ---------------------------------------------------------------------------

def cost_less(a1, b1, a2, b2):
    """a1 + b1 sqrt2 < a2 + b2 sqrt2, exactly (SPEC 10.2)."""
    p, q = a1 - a2, b2 - b1
    if q >= 0:
        return p < 0 or p * p < 2 * q * q
    return p < 0 and p * p > 2 * q * q


class Cost:
    """(straight, diagonal) moves, ordered by the exact value a + b sqrt2."""
    __slots__ = ("a", "b")

    def __init__(self, a, b):
        self.a, self.b = a, b

    def __lt__(self, o):
        return cost_less(self.a, self.b, o.a, o.b)

    def __eq__(self, o):
        return self.a == o.a and self.b == o.b


def neighbours(m, c, allowed):
    x, y = c % m.W, c // m.W
    for dx, dy in DIRS:
        nx, ny = x + dx, y + dy
        if 0 <= nx < m.W and 0 <= ny < m.H:
            nc = ny * m.W + nx
            if allowed[nc]:
                yield nc, (dx != 0 and dy != 0)


def dijkstra(m, src, dst, allowed):
    """Shortest path src -> dst over `allowed` cells (list of cells, or None).
    Cells settle in order of (cost, cell index); a predecessor changes only
    on a strictly lower cost (SPEC 10.2)."""
    n = m.W * m.H
    INF = None
    cost = [INF] * n
    pred = [None] * n
    settled = [False] * n
    cost[src] = Cost(0, 0)
    while True:
        # The unsettled cell of least (cost, index): a linear scan (grids are small).
        best = None
        for c in range(n):
            if settled[c] or cost[c] is None:
                continue
            if best is None or cost[c] < cost[best] or (cost[c] == cost[best] and c < best):
                best = c
        if best is None:
            return None
        settled[best] = True
        if best == dst:
            break
        for nc, diag in neighbours(m, best, allowed):
            if settled[nc]:
                continue
            cand = Cost(cost[best].a + (0 if diag else 1), cost[best].b + (1 if diag else 0))
            if cost[nc] is None or cand < cost[nc]:
                cost[nc] = cand
                pred[nc] = best
    path = [dst]
    while path[-1] != src:
        path.append(pred[path[-1]])
    return path[::-1]


def mobile_route(m, length):
    n = m.W * m.H
    if m.aoi:
        verts = [cell_of(m, v) for v in m.aoi]
    else:
        corners = [(0, 0), (m.W - 1, 0), (m.W - 1, m.H - 1), (0, m.H - 1)]
        verts = []
        for v in corners:
            c = cell_of(m, v)
            if not m.valid[c]:
                raise Invalid("a corner cell is invalid and the mission lists no aoi")
            if c not in verts:
                # GUESS: a 1-wide grid repeats corners; repeated vertices are kept once.
                verts.append(c)
    frontier = [False] * n
    for c in range(n):
        if not m.valid[c]:
            continue
        x, y = c % m.W, c // m.W
        for dx, dy in DIRS:
            nx, ny = x + dx, y + dy
            if not (0 <= nx < m.W and 0 <= ny < m.H) or not m.valid[ny * m.W + nx]:
                frontier[c] = True
                break

    def circuit(allowed):
        if any(not allowed[v] for v in verts):
            return None
        route = [verts[0]]
        for k in range(len(verts)):
            a, b = verts[k], verts[(k + 1) % len(verts)]
            seg = dijkstra(m, a, b, allowed)
            if seg is None:
                return None
            route.extend(seg[1:])
        return route[:-1] if len(route) > 1 else route

    circ = circuit(frontier)
    if circ is None:
        circ = circuit(m.valid)
    if circ is None:
        raise Invalid("the AoI route is disconnected")
    out = []
    while len(out) < length:
        out.extend(circ)
    return out[:length]


# ---------------------------------------------------------------------------
# Plan (FORMATS: plan file)
# ---------------------------------------------------------------------------

def load_plan(path, m):
    with open(path) as f:
        p = json.load(f)
    if p.get("format") != "nartplan-plan" or p.get("version") != 1:
        raise Invalid("not a nartplan-plan version 1")
    by_kind = {"uav": [], "static-ee": [], "mobile-ee": []}
    for a in p["agents"]:
        by_kind[a["kind"]].append([cell_of(m, tuple(xy)) for xy in a["cells"]])
    return by_kind


# ---------------------------------------------------------------------------
# Evaluation (SPEC 5-9, 13)
# ---------------------------------------------------------------------------

def vom(delta, tau, T):
    """SPEC 8, the overflow-safe form, clamped to [-1, 1]."""
    if delta > tau:
        return 1.0
    a = math.exp((delta - tau) / T)
    b = math.exp(-tau / T)
    v = (2.0 * a - b) / (1.0 - b) - 1.0
    return max(-1.0, min(1.0, v))


def smooth_sign(x):
    return x / (1.0 + abs(x))


# The f32 program's error on a link margin: a few ulp of the link budget's
# terms (up to ~150 dB: ulp 1.5e-5 dB) in radio mode; in distance mode a few
# ulp of the distances (relative 6e-8). A CSI is x / (1 + |x|) with x = k *
# margin, so its error is at most k times the margin's.
MARGIN_TOL_DB = 5e-5
MARGIN_TOL_REL_M = 2e-7


def margin_tol(m):
    if m.distance_mode:
        span = m.cell_m * math.hypot(m.W, m.H) + m.dz * (len(m.agents) + 1)
        return MARGIN_TOL_REL_M * (m.range_m + span) + 1e-7
    return MARGIN_TOL_DB


# Margins this close to the usability threshold are "ambiguous": f32 and f64
# may decide the link differently (dB in radio mode, metres in distance mode).
AMBIGUOUS_DB = 1e-3
AMBIGUOUS_M = 1e-4


def rendezvous_steps(m):
    """The global rendezvous steps s_k = k T_R of Baselines B and C (SPEC 9),
    k = 1..n_meetings; none in the other use cases.

    GUESS: L_nom = floor(E0 / (per_metre * cell_m)), the whole straight
    moves E0 pays for."""
    if not m.rendezvous:
        return []
    l_nom = math.floor(m.budget / (m.per_metre * m.cell_m))
    t_r = l_nom // (m.n_meetings + 1)
    return [k * t_r for k in range(1, m.n_meetings + 1)]


def link_margin(m, d):
    """The margin of a link over d metres (SPEC 6): usable iff >= 0; the CSI
    is smooth_sign(csi_k * margin). Metres in distance-only mode, dB in
    radio mode."""
    if m.distance_mode:
        return m.range_m - d + m.csi_eps
    erp = m.erp0 - 10.0 * m.n_exp * math.log10(max(d, m.d0) / m.d0)
    return erp - (m.c_min - m.csi_eps)


class Rest:
    """The remainder mission of a replan at step `s0` (SPEC 11a), in absolute
    steps. Its gains use `prior` (POC' of SPEC 11a) with visits counted from
    the first step of the rest; each VoM's last exchange is the meeting at
    `s0`; agent i's tau is `(s0 + L_i) / n_meetings` with `L_i` its
    remainder lifetime (`lifetime_i - s0`, the cells from its s0 cell on).
    Made by `rest_of`.

    GUESS: step `s0` belongs to the flown part, not to the rest: the visits
    known at `s0` are those of steps `0..=s0` (SPEC 5 adds a step's own
    visits before its exchanges, and the meeting is an exchange at `s0`),
    so POC' already discounts them and the rest is steps `s0 + 1 ..`
    (counting step s0's gains again would double them, against "a later
    visit's gain equals the original mission's").

    GUESS: "tau = (s0 + L) / n_meetings with L the new whole lifetime": L is
    read as the remainder mission's own lifetime (its path from the s0
    cell), so `s0 + L` is the new whole path's length and tau is SPEC 8's
    `lifetime / n_meetings` of the new whole plan. Read literally (L the
    whole path's length) `s0 + L` would count the flown steps twice."""

    def __init__(self, s0, prior):
        self.s0, self.prior = s0, prior
        self.first = s0 + 1     # the first step of the rest (GUESS above)
        self.last = s0          # every agent's last exchange: the meeting

    def tau_life(self, lifetime):
        """`s0 + L` of SPEC 11a for an agent of whole lifetime `lifetime`."""
        return self.s0 + (lifetime - self.s0)


def evaluate(m, plan, rest=None, knowledge=True):
    """Every metric this reference computes, plus `S` (the scale of J's
    error), `ambiguous` (links near the threshold) and `missed` (rendezvous).
    With `rest` (a `Rest`), the sums run over that remainder mission only
    (SPEC 11a); without, over the whole mission (first step 0, POC, last
    exchanges at 0, tau = lifetime / n_meetings). `knowledge=False` skips
    the knowledge tables (SPEC 9: J does not need them): EAK, ETAK and EIK
    are then None."""
    kinds = [a["kind"] for a in m.agents]
    n_uav = kinds.count("uav")
    if n_uav == 0:
        raise OutOfScope("no UAV")
    if len(plan["uav"]) != n_uav:
        raise Invalid(f"plan has {len(plan['uav'])} UAV paths, mission {n_uav} UAVs")
    if len(plan["mobile-ee"]) > 0 and kinds.count("mobile-ee") == 0:
        raise Invalid("plan lists a mobile-ee the mission lacks")

    # UAV paths: validity and energy (SPEC 4).
    paths, energy_used = [], []
    ui = 0
    for a in m.agents:
        if a["kind"] != "uav":
            continue
        path = plan["uav"][ui]
        if not path:
            raise Invalid(f"UAV {ui}: empty path")
        if a["start"] is not None and path[0] != cell_of(m, a["start"]):
            raise Invalid(f"UAV {ui}: does not start at its fixed start")
        for c in path:
            if not m.valid[c]:
                raise Invalid(f"UAV {ui}: cell {c} is not valid")
        e = path_energy(m, path)
        if e > m.budget * (1 + 1e-6):
            raise Invalid(f"UAV {ui}: energy {e} over the budget {m.budget}")
        paths.append(path)
        energy_used.append(e)
        ui += 1
    max_len = max(len(p) for p in paths)

    # Agents: position per step, altitude, lifetime (SPEC 3).
    n_agents = len(m.agents)
    pos, alt, life = [], [], []
    ui = si = 0
    route = None
    for a in m.agents:
        if a["kind"] == "uav":
            pos.append(paths[ui])
            alt.append(m.dz * (ui + 1))
            life.append(len(paths[ui]))
            ui += 1
        elif a["kind"] == "static-ee":
            c = cell_of(m, a["cell"])
            if si < len(plan["static-ee"]):
                listed = plan["static-ee"][si]
                if any(x != c for x in listed):
                    raise Invalid("static-ee listed at another cell")
            pos.append([c] * max_len)
            alt.append(0.0)
            life.append(max_len)
            si += 1
        else:
            route = mobile_route(m, max_len)
            if plan["mobile-ee"]:
                listed = plan["mobile-ee"][0]
                if listed[: len(route)] != route[: len(listed)]:
                    raise Invalid("mobile-ee route differs from SPEC 10's")
            pos.append(route)
            # SPEC 3: |NART| counts every agent, the entity included.
            alt.append(m.dz * n_agents)
            life.append(max_len)
    explorer = [k == "uav" for k in kinds]
    # SPEC 3: external entities are always relays; UAVs are relays when the
    # use case says so (SPEC 14's last column).
    relay = [k != "uav" or "uav" in m.relay_kinds for k in kinds]

    first, prior, last0 = 0, m.poc, 0
    taus = [life[i] / m.n_meetings for i in range(n_agents)]
    if rest is not None:
        first, prior, last0 = rest.first, rest.prior, rest.last
        taus = [rest.tau_life(life[i]) / m.n_meetings for i in range(n_agents)]
    last_any = [last0] * n_agents   # s_i of the single VoM
    last_etd = [last0] * n_agents   # role-based: exchanges with explorers
    last_rel = [last0] * n_agents   # role-based: exchanges with relays

    visits = [0] * (m.W * m.H)
    seen = set()
    hc = [[[0] * (m.W * m.H) for _ in range(n_agents)] for _ in range(n_agents)]
    reports = [0] * n_agents
    J = E = S = tpoc = 0.0
    ambiguous = []
    missed = 0
    n_active_pairs = n_usable = 0
    rdv = set(rendezvous_steps(m))

    vcells = [c for c in range(m.W * m.H) if m.valid[c]]

    def p_detect(i, c):
        v = sum(hc[i][nn][c] for nn in range(n_agents))
        return 1.0 - (1.0 - m.pod) ** v

    def eak_of(i):
        return sum(p_detect(i, c) for c in vcells) / len(vcells)

    series = []
    for s in range(first, max_len):
        active = [s < life[i] for i in range(n_agents)]
        # Gains (SPEC 5): agent index order, explorers only.
        poc_s = 0.0
        for i in range(n_agents):
            if active[i] and explorer[i]:
                c = pos[i][s]
                poc_s += m.pod * (1.0 - m.pod) ** visits[c] * prior[c]
                visits[c] += 1
                seen.add(c)
        # Links (SPEC 6) between every pair of active agents.
        csi = {}
        usable = {}
        for i in range(n_agents):
            for j in range(i + 1, n_agents):
                if not (active[i] and active[j]):
                    continue
                (xi, yi), (xj, yj) = centre(m, pos[i][s]), centre(m, pos[j][s])
                d = math.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (alt[i] - alt[j]) ** 2)
                margin = link_margin(m, d)
                if abs(margin) < (AMBIGUOUS_M if m.distance_mode else AMBIGUOUS_DB):
                    ambiguous.append((s, i, j, margin))
                csi[(i, j)] = csi[(j, i)] = smooth_sign(m.csi_k * margin)
                usable[(i, j)] = usable[(j, i)] = margin >= 0.0
                n_active_pairs += 1
                n_usable += margin >= 0.0
        if s in rdv:
            uavs = [i for i in range(n_agents) if explorer[i] and active[i]]
            if any(not usable[(i, j)] for i in uavs for j in uavs if i < j):
                missed += 1
        # Cooperation (SPEC 8, 9), with each s_i as before this step's exchanges.
        sum_c = sum_abs_c = 0.0
        rows = [dict(step=s, agent=i, active=active[i]) for i in range(n_agents)]
        for i in range(n_agents):
            if not active[i]:
                rows[i]["reward"] = 0.0
                continue
            if m.role_based:
                v_etd = vom(s - last_etd[i], taus[i], m.t_sys)
                v_rel = vom(s - last_rel[i], taus[i], m.t_sys)
            else:
                v_etd = v_rel = vom(s - last_any[i], taus[i], m.t_sys)
            partners = [j for j in range(n_agents) if j != i and active[j]]
            row = rows[i]
            row.update(cell=pos[i][s], vom_etd=v_etd, vom_relay=v_rel,
                       csi=max((csi[(i, j)] for j in partners), default=None),
                       csi_etd=max((csi[(i, j)] for j in partners if explorer[j]), default=None),
                       csi_relay=max((csi[(i, j)] for j in partners if relay[j]), default=None))
            c_i = 0.0
            for w, v, group in ((m.w1, v_etd, explorer), (m.w2, v_rel, relay)):
                members = [csi[(i, j)] for j in partners if group[j]]
                if not members or m.reward == "none":
                    continue
                k_csi = max(members)
                if m.reward == "csi":
                    c_i += w * k_csi
                elif m.reward == "vom":
                    # GUESS: "vom" keeps the group condition (a group without an
                    # active partner still contributes 0).
                    c_i += w * v
                else:
                    c_i += w * v * k_csi
            row["reward"] = c_i
            sum_c += c_i
            sum_abs_c += abs(c_i)
        disc = math.exp(-m.discount * s)
        J += disc * poc_s * (1.0 + sum_c)
        S += disc * poc_s * (1.0 + sum_abs_c)
        E += disc * poc_s
        tpoc += poc_s
        # Exchanges (SPEC 7): VoM resets, reports, knowledge (simultaneous).
        for i in range(n_agents):
            if active[i] and explorer[i]:
                hc[i][i][pos[i][s]] += 1
        before = [[row[:] for row in hc[i]] for i in range(n_agents)] if knowledge else None
        for i in range(n_agents):
            for j in range(n_agents):
                if i == j or not usable.get((i, j), False):
                    continue
                reports[i] += 1
                last_any[i] = s
                if explorer[j]:
                    last_etd[i] = s
                if relay[j]:
                    last_rel[i] = s
                for nn in range(n_agents if knowledge else 0):
                    mine, other = hc[i][nn], before[j][nn]
                    for c in range(m.W * m.H):
                        if other[c] > mine[c]:
                            mine[c] = other[c]
        for i in range(n_agents):
            rows[i].update(poc_gain=poc_s, eak=eak_of(i) if knowledge else None, reports=reports[i],
                           partners=sorted(j for j in range(n_agents)
                                           if j != i and usable.get((i, j), False)))
        series.extend(rows)

    # Knowledge metrics (SPEC 5, 13) at the end of the mission.
    if knowledge:
        eak = [eak_of(i) for i in range(n_agents)]
        etak = sum(eak) / n_agents
        eik = sum(min(p_detect(i, c) for i in range(n_agents)) for c in vcells) / len(vcells)
    else:
        etak = eik = None
    expl = [i for i in range(n_agents) if explorer[i]]
    etr = sum(reports[i] for i in expl)
    eart = sum((life[i] / reports[i]) if reports[i] else life[i] for i in expl) / len(expl)
    return {
        "J": J, "E": E, "TPOC": 100.0 * tpoc, "EP": len(seen) / m.n_valid,
        "ETR": etr, "EART": eart, "ETAK": etak, "EIK": eik,
        "lifetimes": [len(p) for p in paths], "energy_used": energy_used, "reports": reports,
        "S": S, "ambiguous": ambiguous, "missed": missed, "route": route,
        "rendezvous_steps": sorted(x for x in rdv if x < max_len),
        "series": series, "pairs": n_active_pairs, "usable_pairs": n_usable,
    }


# ---------------------------------------------------------------------------
# Replanning at a rendezvous (SPEC 11a)
# ---------------------------------------------------------------------------

def known_visits(m, plan, s0):
    """v(c): the visits of every explorer (every UAV, lost ones included) at
    steps 0..=s0 of `plan` (SPEC 5, 11a), as they are all known once every
    agent meets at s0: each explorer adds its own visit of step s0 before
    the meeting's exchange."""
    v = [0] * (m.W * m.H)
    for path in plan["uav"]:
        for c in path[: s0 + 1]:
            v[c] += 1
    return v


def rest_prior(m, plan, s0, updated=None):
    """POC' of SPEC 11a: POC(c) (1 - pod)^v(c) with v the known visits of
    `plan` at s0; an updated map `updated` (a list per cell) replaces it.

    GUESS: "an updated map replaces POC" is read as replacing the prior of
    the rest, POC', as a whole (the map is what is believed at s0, a search
    already accounted for), not POC inside the formula (it would then be
    discounted by the visits again)."""
    if updated is not None:
        return [updated[c] if m.valid[c] else 0.0 for c in range(m.W * m.H)]
    v = known_visits(m, plan, s0)
    return [m.poc[c] * (1.0 - m.pod) ** v[c] for c in range(m.W * m.H)]


def without_lost(plan, s0, lost):
    """The plan with each lost UAV's path ended at s0 (SPEC 11a)."""
    out = {k: [list(p) for p in v] for k, v in plan.items()}
    for u in lost:
        out["uav"][u] = out["uav"][u][: s0 + 1]
    return out


def rest_of(m, current, s0, updated=None):
    """The remainder mission of a replan of `current` at s0 (SPEC 11a)."""
    return Rest(s0, rest_prior(m, current, s0, updated))


def evaluate_rest(m, current, plan, s0, lost=(), updated=None):
    """J, E, ... over the rest (SPEC 11a) of `plan` (default: the current
    plan, its lost UAVs' paths ended at s0), the prior from the current
    plan's visits at s0 (or the `updated` map)."""
    rest = rest_of(m, current, s0, updated)
    if plan is None:
        plan = without_lost(current, s0, lost)
    ref = evaluate(m, plan, rest, knowledge=False)
    ref["J_tol"] = j_tolerance(m, ref)
    return ref


# ---------------------------------------------------------------------------
# Comparison with `nartplan eval --json`
# ---------------------------------------------------------------------------

# Relative tolerances (README: why). J is compared against S, the sum of the
# absolute values of its terms, since J itself can be near 0.
TOL_J = 1e-4
TOL_REL = 1e-5


def run_program(binary, mission, plan, series=None):
    extra = ["--series", series] if series else []
    r = subprocess.run([binary, "eval", mission, plan, "--json"] + extra, capture_output=True, text=True)
    if r.returncode != 0:
        return None, r.stderr.strip()
    return json.loads(r.stdout), None


def j_tolerance(m, ref):
    """TOL_J relative to S, plus what the CSI's conditioning adds: each C_i
    can be off by (|w1| + |w2|) k margin_tol, weighted like E."""
    n = len(m.agents)
    csi_part = n * (abs(m.w1) + abs(m.w2)) * m.csi_k * margin_tol(m) * ref["E"]
    return TOL_J * max(ref["S"], 1e-12) + csi_part + 1e-9


def compare(ref, got):
    """A list of (key, reference, program) that disagree."""
    bad = []
    for key in ("E", "TPOC", "EP", "EART", "ETAK", "EIK"):
        a, b = ref[key], got.get(key)
        if b is None or abs(a - b) > TOL_REL * max(abs(a), 1e-12) + 1e-9:
            bad.append((key, a, b))
    a, b = ref["J"], got.get("J")
    if b is None or abs(a - b) > ref["J_tol"]:
        bad.append(("J", a, b))
    if got.get("ETR") != ref["ETR"]:
        bad.append(("ETR", ref["ETR"], got.get("ETR")))
    if "reports" in got and list(got["reports"]) != list(ref["reports"]):
        bad.append(("reports", ref["reports"], got["reports"]))
    gl = got.get("lifetimes")
    if gl is not None and list(gl) != list(ref["lifetimes"]):
        bad.append(("lifetimes", ref["lifetimes"], gl))
    ge = got.get("energy_used")
    if ge is not None:
        if len(ge) < len(ref["energy_used"]) or any(
                abs(x - y) > TOL_REL * max(abs(x), 1.0) for x, y in zip(ref["energy_used"], ge)):
            bad.append(("energy_used", ref["energy_used"], ge))
    return bad


SERIES_TOL = 1e-5   # absolute, on values in [-1, 1] (VoM, CSI) or [0, 1] (EAK)


def read_series(path):
    with open(path) as f:
        lines = f.read().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, ln.split(","))) for ln in lines[1:]]


def compare_series(m, ref, rows):
    """(step, agent, column, reference, program) of the first disagreements."""
    bad = []
    if len(rows) != len(ref["series"]):
        return [(None, None, "rows", len(ref["series"]), len(rows))]
    wsum = abs(m.w1) + abs(m.w2)
    csi_tol = SERIES_TOL + m.csi_k * margin_tol(m)
    for r, g in zip(ref["series"], rows):
        def num(key, tol):
            a, b = r.get(key), g[key]
            if a is None:
                if b != "":
                    bad.append((r["step"], r["agent"], key, None, b))
                return
            if b == "" or abs(a - float(b)) > tol:
                bad.append((r["step"], r["agent"], key, a, b))
        if int(g["step"]) != r["step"] or int(g["agent"]) != r["agent"]:
            return [(r["step"], r["agent"], "order", (r["step"], r["agent"]), (g["step"], g["agent"]))]
        if (g["active"] == "1") != r["active"]:
            bad.append((r["step"], r["agent"], "active", r["active"], g["active"]))
            continue
        num("poc_gain", TOL_REL * max(abs(r["poc_gain"]), 1e-12) + 1e-12)
        num("eak", SERIES_TOL)
        num("reward", csi_tol * max(wsum, 1e-12))
        if int(g["reports"]) != r["reports"]:
            bad.append((r["step"], r["agent"], "reports", r["reports"], g["reports"]))
        if r["active"]:
            c = r["cell"]
            if (int(g["x"]), int(g["y"])) != (c % m.W, c // m.W):
                bad.append((r["step"], r["agent"], "cell", (c % m.W, c // m.W), (g["x"], g["y"])))
            for key in ("vom_etd", "vom_relay"):
                num(key, SERIES_TOL)
            for key in ("csi", "csi_etd", "csi_relay"):
                num(key, csi_tol)
        names = g["partners"].split(";") if g["partners"] else []
        if len(names) != len(r["partners"]):
            bad.append((r["step"], r["agent"], "partners", r["partners"], g["partners"]))
    return bad


def main(argv):
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mission")
    ap.add_argument("plan")
    ap.add_argument("--nartplan", help="compare with `NARTPLAN eval M P --json`")
    a = ap.parse_args(argv)
    m = load_mission(a.mission)
    ref = evaluate(m, load_plan(a.plan, m))
    ref["J_tol"] = j_tolerance(m, ref)
    out = {k: v for k, v in ref.items() if k not in ("route", "series")}
    print(json.dumps(out, indent=1))
    if a.nartplan:
        import os
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            spath = os.path.join(tmp, "series.csv")
            got, err = run_program(a.nartplan, a.mission, a.plan, spath)
            if got is None:
                print(f"nartplan refused the plan: {err}")
                return 1
            bad = compare(ref, got)
            sbad = compare_series(m, ref, read_series(spath))
        for s, i, k, x, y in sbad[:20]:
            print(f"MISMATCH series step {s} agent {i} {k}: reference {x!r}, nartplan {y!r}")
        if len(sbad) > 20:
            print(f"... {len(sbad)} series values differ")
        bad += [("series", len(sbad), None)] if sbad else []
        for key, x, y in bad:
            print(f"MISMATCH {key}: reference {x}, nartplan {y}")
        if ref["ambiguous"]:
            print(f"note: {len(ref['ambiguous'])} link(s) within the ambiguity tolerance of the threshold")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
