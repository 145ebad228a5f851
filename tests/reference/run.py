#!/usr/bin/env python3
"""Checks `nartplan eval --json` against the independent reference
tests/reference/spec_eval.py on a fixed, seeded set of random small missions
and plans, and on the bundled example mission+plan pairs.

    python3 tests/reference/run.py [--nartplan BIN] [--cases N] [--seed S] [--keep DIR] [-v]

BIN defaults to $NARTPLAN, else target/release/nartplan. Exits 1 on any
mismatch that is not a listed known difference, printing the case, both
values and the files (kept in DIR, or in a temporary directory that is then
left in place for the failing cases).
"""

import argparse
import collections
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spec_eval  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Known differences: case name -> reason. Each is still run and printed; a
# listed case that agrees again is reported too (so the list can shrink).
KNOWN = {}

DIRS = spec_eval.DIRS


# ---------------------------------------------------------------------------
# Random missions
# ---------------------------------------------------------------------------

def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def toml_text(sections, agents):
    out = []
    for name, table in sections.items():
        if table is None:
            continue
        out.append(f"[{name}]")
        for k, v in table.items():
            out.append(f"{k} = {toml_value(v)}")
        out.append("")
    for a in agents:
        out.append("[[agent]]")
        for k, v in a.items():
            out.append(f"{k} = {toml_value(v)}")
        out.append("")
    return "\n".join(out)


def connected(valid, W, H):
    cells = [c for c in range(W * H) if valid[c]]
    if not cells:
        return False
    seen = {cells[0]}
    todo = [cells[0]]
    while todo:
        c = todo.pop()
        x, y = c % W, c // W
        for dx, dy in DIRS:
            nx, ny = x + dx, y + dy
            if 0 <= nx < W and 0 <= ny < H and valid[ny * W + nx] and ny * W + nx not in seen:
                seen.add(ny * W + nx)
                todo.append(ny * W + nx)
    return len(seen) == len(cells)


# The scenarios: (use case, cooperation overrides). Every use case in scope,
# the reward ablations, role_based on and off.
SCENARIOS = [
    ("baseline-a", {}),
    ("baseline-b", {}),
    ("baseline-c", {}),
    ("mug", {}),
    ("mug", {"reward": "none"}),
    ("mug", {"reward": "csi"}),
    ("mug", {"reward": "vom"}),
    ("mug", {"reward": "both"}),
    ("mug", {"role_based": True}),
    ("s-ee", {}),
    ("s-ee", {"role_based": True}),
    ("s-ee", {"w1": 0.4, "w2": 0.6}),
    ("m-ee1", {}),
    ("m-ee2", {}),
    ("m-ee1", {"role_based": True, "reward": "csi"}),
    ("m-ee2", {"reward": "vom"}),
    # A static entity in a use case whose relays it is not: it still links,
    # exchanges and reports (SPEC 6, 7), but is neither explorer nor relay.
    ("mug", {"+static-ee": True}),
    ("baseline-a", {"+static-ee": True}),
    ("m-ee1", {"+static-ee": True}),
]


def gen_case(rng, scenario):
    use_case, coop_over = scenario
    coop_over = dict(coop_over)
    extra_see = coop_over.pop("+static-ee", False)
    W, H = rng.randint(3, 12), rng.randint(3, 12)
    n = W * H
    mobile = use_case.startswith("m-ee")
    # Invalid cells in about a third of the missions.
    valid = [True] * n
    if rng.random() < 0.35:
        for _ in range(100):
            frac = rng.uniform(0.05, 0.3)
            valid = [rng.random() >= frac for _ in range(n)]
            if sum(valid) >= 2 and (not mobile or connected(valid, W, H)):
                break
        else:
            valid = [True] * n
    vcells = [c for c in range(n) if valid[c]]
    grid = {"width": W, "height": H}
    cell_m = rng.choice([2.0, 5.0, 20.0, 50.0, 100.0, 150.0, 200.0, 73.5])
    grid["cell_m"] = cell_m
    if rng.random() < 0.3:
        grid["altitude_step_m"] = rng.choice([1.0, 2.0, 5.0, 12.5])
    dz = grid.get("altitude_step_m", 2.0)
    if not all(valid):
        grid["valid"] = ["".join("." if valid[y * W + x] else "#" for x in range(W))
                         for y in range(H - 1, -1, -1)]
    corners = [0, W - 1, (H - 1) * W + W - 1, (H - 1) * W]
    if mobile and (not all(valid[c] for c in corners) or rng.random() < 0.3):
        k = rng.randint(2, 5)
        verts = rng.sample(vcells, min(k, len(vcells)))
        grid["aoi"] = [[c % W, c // W] for c in verts]

    # POC.
    r = rng.random()
    if r < 0.45:
        poc = {"kind": "uniform", "total": round(rng.uniform(0.2, 1.0), 4)}
    elif r < 0.8:
        raw = [[round(rng.uniform(0, 1), 3) for _ in range(W)] for _ in range(H)]
        if rng.random() < 0.5:
            poc = {"kind": "table", "total": round(rng.uniform(0.2, 1.0), 4), "values": raw}
        else:
            # No total: the values are taken as they are, so keep their sum <= 1.
            s = sum(raw[H - 1 - (c // W)][c % W] for c in vcells) or 1.0
            scale = rng.uniform(0.3, 0.99) / s
            poc = {"kind": "table",
                   "values": [[v * scale for v in row] for row in raw]}
    else:
        comps = [{"x": round(rng.uniform(0, W - 1), 2), "y": round(rng.uniform(0, H - 1), 2),
                  "sigma": round(rng.uniform(0.5, 3.0), 2), "weight": round(rng.uniform(0.1, 1.0), 2)}
                 for _ in range(rng.randint(1, 3))]
        poc = {"kind": "gaussian-mixture", "total": round(rng.uniform(0.2, 1.0), 4),
               "components": comps}

    sensor = {"pod": round(rng.uniform(0.2, 0.95), 3)} if rng.random() < 0.6 else None
    per_metre = rng.choice([0.1164, 0.1164, 0.05, 0.3])
    per_degree = rng.choice([0.0173, 0.0173, 0.0, 0.05])
    steps_nominal = rng.randint(3, 40)
    budget = round(per_metre * cell_m * steps_nominal + rng.uniform(0, per_metre * cell_m), 3)
    energy = {"budget": budget, "per_metre": per_metre, "per_degree": per_degree}

    # Radio: links that come and go on this grid.
    radio = {}
    span = cell_m * max(W, H)
    rr = rng.random()
    if use_case == "baseline-b" and rng.random() < 0.7:
        radio["range_m"] = round(rng.uniform(0.2, 1.0) * span, 3)   # distance mode by default
    elif rr < 0.25:
        radio["mode"] = "distance"
        radio["range_m"] = round(rng.uniform(0.1, 0.8) * span + dz, 3)
        if rng.random() < 0.5:
            radio["csi_k"] = rng.choice([0.05, 0.4, 2.0])
        if rng.random() < 0.3:
            radio["csi_eps"] = rng.choice([1e-6, 0.5])
    elif rr < 0.5:
        radio["profile"] = "802.11g"          # range about 444 m
        if span < 300:
            radio["tx_power_dbm"] = round(rng.uniform(-30.0, 0.0), 2)
    else:
        # A free radio whose range is a fraction of the grid.
        n_exp = rng.choice([2.0, 2.0, 2.7, 3.5])
        freq = rng.choice([2.4e9, 868e6, 5.8e9])
        d0 = rng.choice([1.0, 1.0, 10.0])
        want = rng.uniform(0.15, 0.9) * span + 1.0
        lam = 3e8 / freq
        pl0 = 20 * math.log10(4 * math.pi * d0 / lam)
        sens = -73.0
        tx = sens + pl0 + 10 * n_exp * math.log10(max(want, d0) / d0)
        radio.update({"tx_power_dbm": round(tx, 2), "frequency_hz": freq,
                      "path_loss_exponent": n_exp, "reference_distance_m": d0,
                      "sensitivity_dbm": sens})
        if rng.random() < 0.3:
            radio["tx_gain_dbi"] = 2.0
            radio["rx_gain_dbi"] = 1.5
            radio["system_loss_db"] = 3.5
        if rng.random() < 0.2:
            radio["fade_margin_db"] = 2.0
        if rng.random() < 0.2:
            radio["shadowing_sigma_db"] = 4.0
            radio["link_probability"] = rng.choice([0.5, 0.9, 0.75])
        if rng.random() < 0.15:
            radio["reference_loss_db"] = round(pl0 + rng.uniform(-3, 3), 2)
        if rng.random() < 0.4:
            radio["csi_k"] = rng.choice([0.05, 0.4, 2.0, 10.0])

    coop = {"use_case": use_case}
    if rng.random() < 0.5:
        coop["n_meetings"] = rng.randint(1, 6)
    if rng.random() < 0.3:
        coop["t_sys"] = rng.choice([0.5, 1.0, 2.0, 3.0])
    if rng.random() < 0.3:
        coop["discount"] = rng.choice([0.0, 0.01, 0.05])
    coop.update(coop_over)

    # Agents.
    n_uav = rng.randint(1, 5)
    agents = []
    starts = []
    for _ in range(n_uav):
        a = {"kind": "uav"}
        if rng.random() < 0.3:
            c = rng.choice(vcells)
            a["start"] = [c % W, c // W]
            starts.append(c)
        else:
            starts.append(None)
        agents.append(a)
    if use_case == "s-ee" or extra_see:
        n_see = 1 if extra_see else rng.choices([0, 1, 2], [1, 8, 1])[0]
        for _ in range(n_see):
            c = rng.choice(vcells)
            agents.insert(rng.randint(0, len(agents)), {"kind": "static-ee", "cell": [c % W, c // W]})
    if mobile:
        agents.insert(rng.randint(0, len(agents)), {"kind": "mobile-ee"})

    sections = {"grid": grid, "poc": poc, "sensor": sensor, "energy": energy,
                "radio": radio or None, "cooperation": coop}
    text = toml_text(sections, agents)

    # Plan: a random walk per UAV within the energy budget (SPEC 4, in f64
    # with a margin so the f32 check cannot disagree).
    m = spec_eval.Mission()
    m.W, m.H, m.cell_m, m.per_metre, m.per_degree = W, H, cell_m, per_metre, per_degree
    paths = []
    for st in starts:
        c = st if st is not None else rng.choice(vcells)
        path = [c]
        want = rng.choice([1, rng.randint(1, 8), rng.randint(2, 80)])
        tries = 0
        while len(path) < want and tries < 200:
            tries += 1
            x, y = c % W, c // W
            nb = [(x + dx, y + dy) for dx, dy in DIRS
                  if 0 <= x + dx < W and 0 <= y + dy < H and valid[(y + dy) * W + x + dx]]
            if not nb:
                break
            nx, ny = rng.choice(nb)
            nc = ny * W + nx
            if spec_eval.path_energy(m, path + [nc]) > budget - 1e-3:
                break
            path.append(nc)
            c = nc
        paths.append(path)
    plan = {"format": "nartplan-plan", "version": 1, "agents": []}
    ui = 0
    list_entities = rng.random() < 0.3
    for a in agents:
        if a["kind"] == "uav":
            plan["agents"].append({"name": f"uav{ui}", "kind": "uav",
                                   "cells": [[c % W, c // W] for c in paths[ui]]})
            ui += 1
        elif a["kind"] == "static-ee" and list_entities:
            plan["agents"].append({"name": "gs", "kind": "static-ee", "cells": [a["cell"]]})
    return text, json.dumps(plan)


def special_cases():
    """Hand-made cases at the edges of SPEC 4 and 6: (name, mission, plan,
    expect) with expect "ok" (both evaluate), "invalid" (both refuse) or
    "ambiguous" (a link on its threshold)."""
    def mission(grid, energy=None, radio=None, coop=None, agents=None):
        sec = {"grid": grid, "poc": {"kind": "uniform", "total": 0.5},
               "energy": energy, "radio": radio, "cooperation": coop or {"use_case": "mug"}}
        return toml_text(sec, agents or [{"kind": "uav"}])

    def plan(*paths, entities=()):
        ag = [{"name": f"uav{i}", "kind": "uav", "cells": [list(c) for c in p]} for i, p in enumerate(paths)]
        ag += [{"name": f"e{i}", "kind": k, "cells": [list(c) for c in cells]}
               for i, (k, cells) in enumerate(entities)]
        return json.dumps({"format": "nartplan-plan", "version": 1, "agents": ag})

    line = [(x, 0) for x in range(6)]
    g8 = {"width": 8, "height": 3, "cell_m": 200.0}
    paper = {"per_metre": 0.1164, "per_degree": 0.0173}
    out = [
        # Five straight 200 m moves cost exactly the budget 116.4 (SPEC 4's f32 tolerance).
        ("budget-exact", mission(g8, dict(paper, budget=116.4)), plan(line), "ok"),
        # Three moves and one 90 degree turn: 3 * 23.28 + 90 * 0.0173 = 71.397.
        ("budget-exact-turn", mission(g8, dict(paper, budget=71.397)),
         plan([(0, 0), (1, 0), (2, 0), (2, 1)]), "ok"),
        ("budget-over", mission(g8, dict(paper, budget=116.39)), plan(line), "invalid"),
        ("not-adjacent", mission(g8), plan([(0, 0), (2, 0)]), "invalid"),
        ("stay-is-not-a-move", mission(g8), plan([(0, 0), (0, 0)]), "invalid"),
        ("invalid-cell", mission(dict(g8, valid=["........", "........", ".#......"])),
         plan([(0, 0), (1, 0)]), "invalid"),
        ("wrong-start", mission(g8, agents=[{"kind": "uav", "start": [3, 1]}]),
         plan([(0, 0), (1, 0)]), "invalid"),
        ("fixed-start", mission(g8, agents=[{"kind": "uav", "start": [3, 1]}, {"kind": "uav"}]),
         plan([(3, 1), (4, 2)], [(7, 0), (6, 1), (5, 1)]), "ok"),
        # Distance mode on its threshold: cells of 6 m, dz 8 m, range 10 m; UAVs 0 and 1 in
        # neighbouring cells are sqrt(6^2 + 8^2) = 10 m apart (usable, d <= R + eps).
        ("distance-tie", mission({"width": 4, "height": 4, "cell_m": 6.0, "altitude_step_m": 8.0},
                                 radio={"mode": "distance", "range_m": 10.0},
                                 agents=[{"kind": "uav"}, {"kind": "uav"}]),
         plan([(0, 0), (1, 0), (2, 0)], [(1, 0), (2, 0), (2, 1)]), "ambiguous"),
        # Radio links closer than the reference distance d0 = 10 m (evaluated at d0).
        ("below-d0", mission({"width": 3, "height": 3, "cell_m": 4.0},
                             radio={"reference_distance_m": 10.0, "tx_power_dbm": -20.0},
                             agents=[{"kind": "uav"}, {"kind": "uav"}, {"kind": "uav"}]),
         plan([(0, 0), (1, 1), (2, 2)], [(0, 0), (1, 1), (1, 2)], [(2, 2), (1, 1), (0, 0)]), "ok"),
        # The S-EE use case without a static entity: no relay at all, J = E.
        ("s-ee-without-entity", mission(g8, coop={"use_case": "s-ee"}, agents=[{"kind": "uav"}] * 2),
         plan(line, [(7, 2), (6, 2), (5, 1)]), "ok"),
        # A listed static entity at its cell, every step.
        ("s-ee-listed", mission(g8, coop={"use_case": "s-ee"},
                                agents=[{"kind": "uav"}, {"kind": "static-ee", "cell": [4, 1]}]),
         plan(line, entities=[("static-ee", [(4, 1)] * 6)]), "ok"),
        ("s-ee-misplaced", mission(g8, coop={"use_case": "s-ee"},
                                   agents=[{"kind": "uav"}, {"kind": "static-ee", "cell": [4, 1]}]),
         plan(line, entities=[("static-ee", [(4, 2)])]), "invalid"),
    ]
    # The mobile entity on degenerate grids and AoI lists (SPEC 10), and a
    # crowd of 14 UAVs with a static entity.
    uav = {"kind": "uav"}
    mee = {"kind": "mobile-ee"}
    mc = {"use_case": "m-ee1", "n_meetings": 3}
    out += [
        ("mee-1x5", mission({"width": 1, "height": 5, "cell_m": 50.0}, coop=mc, agents=[uav, mee, uav]),
         plan([(0, 0), (0, 1), (0, 2)], [(0, 4), (0, 3), (0, 2), (0, 1), (0, 0), (0, 1)]), "ok"),
        ("mee-5x1", mission({"width": 5, "height": 1, "cell_m": 50.0}, coop=dict(mc, use_case="m-ee2"),
                            agents=[uav, mee]),
         plan([(4, 0), (3, 0), (2, 0), (1, 0), (0, 0), (1, 0), (2, 0)]), "ok"),
        ("mee-aoi-one-vertex", mission({"width": 6, "height": 6, "cell_m": 50.0, "aoi": [[2, 2]]},
                                       coop=mc, agents=[uav, uav, mee]),
         plan([(0, 0), (1, 1), (2, 2), (3, 3)], [(5, 5), (4, 4)]), "ok"),
        ("mee-aoi-inner-vertex", mission({"width": 6, "height": 6, "cell_m": 50.0,
                                          "aoi": [[0, 0], [3, 3], [5, 0]]},
                                         coop=mc, agents=[uav, mee, uav]),
         plan([(0, 5), (1, 4), (2, 3), (3, 2), (4, 1), (5, 0), (5, 1)], [(2, 2), (2, 3)]), "ok"),
        ("crowd", mission({"width": 8, "height": 8, "cell_m": 50.0}, radio={"tx_power_dbm": -5.0},
                          coop={"use_case": "s-ee", "n_meetings": 7, "t_sys": 0.1},
                          agents=[uav] * 14 + [{"kind": "static-ee", "cell": [3, 3]}]),
         plan(*[[(k + i // 8, i % 8) for k in range(1 + i % 5)] for i in range(14)]),
         "ok"),
    ]
    return out


# ---------------------------------------------------------------------------
# Running and comparing
# ---------------------------------------------------------------------------

def describe(case, kind_note, bad, ref, got, mpath, ppath):
    lines = [f"{kind_note} {case}: {mpath} {ppath}"]
    for key, a, b in bad:
        extra = f" (S = {ref['S']:.6g})" if key == "J" else ""
        lines.append(f"    {key}: reference {a!r}, nartplan {b!r}{extra}")
    return "\n".join(lines)


shape = collections.Counter()


def check(case, mpath, ppath, binary, counts, failures, verbose, tmp):
    try:
        m = spec_eval.load_mission(mpath)
        plan = spec_eval.load_plan(ppath, m)
        ref = spec_eval.evaluate(m, plan)
        ref["J_tol"] = spec_eval.j_tolerance(m, ref)
    except spec_eval.OutOfScope as e:
        counts["out of scope"] += 1
        print(f"out of scope {case}: {e}")
        return True
    except spec_eval.Invalid as e:
        got, err = spec_eval.run_program(binary, mpath, ppath)
        if got is None:
            counts["invalid (both refuse)"] += 1
            if verbose:
                print(f"invalid {case}: reference: {e}; nartplan: {err}")
            return True
        failures.append((case, f"MISMATCH {case}: the reference refuses ({e}), nartplan accepts\n"
                               f"    {mpath} {ppath}"))
        return False
    use = m.use_case
    # The series goes to the work directory (never beside a bundled example).
    spath = os.path.join(tmp, case.replace("/", "_") + ".series.csv")
    got, err = spec_eval.run_program(binary, mpath, ppath, spath)
    if got is None:
        msg = f"MISMATCH {case}: nartplan refused a plan the reference accepts: {err}\n    {mpath} {ppath}"
        failures.append((case, msg))
        return False
    bad = spec_eval.compare(ref, got)
    if "missed_rendezvous" in got and m.rendezvous and got["missed_rendezvous"] != ref["missed"]:
        bad.append(("missed_rendezvous", ref["missed"], got["missed_rendezvous"]))
    sbad = spec_eval.compare_series(m, ref, spec_eval.read_series(spath))
    if sbad:
        shown = "; ".join(f"step {s} agent {i} {k}: {x!r} vs {y!r}" for s, i, k, x, y in sbad[:4])
        bad.append(("series", f"{len(sbad)} value(s) differ, first: {shown}", spath))
    counts[use] += 1
    if ref["ambiguous"]:
        counts["ambiguous"] += 1
    # How much of the model the case exercises.
    if 0 < ref["usable_pairs"] < ref["pairs"]:
        shape["links come and go"] += 1
    elif ref["pairs"] and ref["usable_pairs"] == ref["pairs"]:
        shape["every link usable"] += 1
    elif ref["pairs"]:
        shape["no link usable"] += 1
    else:
        shape["no pair"] += 1
    if abs(ref["J"] - ref["E"]) > 1e-9:
        shape["J != E"] += 1
    if ref["rendezvous_steps"]:
        shape["rendezvous reached"] += 1
        if ref["missed"]:
            shape["rendezvous missed"] += 1
    if m.distance_mode:
        shape["distance mode"] += 1
    if not all(m.valid):
        shape["invalid cells"] += 1
    if not bad:
        if case in KNOWN:
            print(f"known difference {case} now AGREES: remove it from KNOWN ({KNOWN[case]})")
        elif verbose:
            print(f"ok {case} ({use}) J {ref['J']:.6g}")
        return True
    if ref["ambiguous"]:
        s, i, j, margin = ref["ambiguous"][0]
        print(describe(case, "ambiguous (a link within tolerance of its threshold, "
                             f"step {s} agents {i}-{j} margin {margin:.3g}; not a failure)",
                       bad, ref, got, mpath, ppath))
        return True
    if case in KNOWN:
        print(describe(case, f"known difference ({KNOWN[case]})", bad, ref, got, mpath, ppath))
        counts["known"] += 1
        return True
    failures.append((case, describe(case, "MISMATCH", bad, ref, got, mpath, ppath)))
    return False


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--nartplan", default=os.environ.get("NARTPLAN",
                                                         os.path.join(ROOT, "target", "release", "nartplan")))
    ap.add_argument("--cases", type=int, default=240)
    ap.add_argument("--seed", type=int, default=20261224)
    ap.add_argument("--keep", help="write the cases here and keep them")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    if not os.access(a.nartplan, os.X_OK):
        print(f"nartplan binary {a.nartplan} not found: build it (cargo build --release -p nartplan-cli) "
              "or pass --nartplan / set NARTPLAN", file=sys.stderr)
        return 2
    t0 = time.time()
    tmp = a.keep or tempfile.mkdtemp(prefix="nartplan-reference-")
    os.makedirs(tmp, exist_ok=True)
    counts = collections.Counter()
    failures = []

    # The bundled examples.
    ex = os.path.join(ROOT, "examples")
    for name in sorted(os.listdir(ex)):
        if name.endswith(".plan.json"):
            mission = os.path.join(ex, name[: -len(".plan.json")] + ".toml")
            if os.path.exists(mission):
                counts["bundled"] += 1
                check(f"examples/{name}", mission, os.path.join(ex, name), a.nartplan, counts, failures,
                      a.verbose, tmp)

    for name, text, plan, expect in special_cases():
        case = "special-" + name
        mpath = os.path.join(tmp, case + ".toml")
        ppath = os.path.join(tmp, case + ".plan.json")
        with open(mpath, "w") as f:
            f.write(text)
        with open(ppath, "w") as f:
            f.write(plan)
        before = len(failures), counts["invalid (both refuse)"], counts["ambiguous"]
        check(case, mpath, ppath, a.nartplan, counts, failures, a.verbose, tmp)
        after = len(failures), counts["invalid (both refuse)"], counts["ambiguous"]
        if after[0] == before[0]:
            got = {"invalid": after[1] > before[1], "ambiguous": after[2] > before[2]}
            if expect in got and not got[expect]:
                failures.append((case, f"MISMATCH {case}: expected {expect}; {mpath} {ppath}"))
            if expect == "ok" and (got["invalid"]):
                failures.append((case, f"MISMATCH {case}: expected a valid plan; {mpath} {ppath}"))

    rng = random.Random(a.seed)
    for k in range(a.cases):
        scen = SCENARIOS[k % len(SCENARIOS)]
        text, plan = gen_case(rng, scen)
        case = f"case{k:03d}"
        mpath = os.path.join(tmp, case + ".toml")
        ppath = os.path.join(tmp, case + ".plan.json")
        with open(mpath, "w") as f:
            f.write(text)
        with open(ppath, "w") as f:
            f.write(plan)
        check(case, mpath, ppath, a.nartplan, counts, failures, a.verbose, tmp)
        # Every fourth mission also with a plan of the planner (small
        # budget): optimised plans gather the UAVs and sit on link edges.
        if k % 4 == 0:
            pp = os.path.join(tmp, case + "-planned.plan.json")
            r = subprocess.run([a.nartplan, "plan", mpath, "--budget", "3000", "--chains", "2",
                                "--seed", str(k), "-o", pp], capture_output=True, text=True)
            if r.returncode != 0:
                counts["planner refused"] += 1
                if a.verbose:
                    print(f"planner refused {case}: {r.stderr.strip()}")
            else:
                counts["planned"] += 1
                check(case + "-planned", mpath, pp, a.nartplan, counts, failures, a.verbose, tmp)

    print()
    print("cases per use case: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    print("what they exercise: " + ", ".join(f"{k} {v}" for k, v in sorted(shape.items())))
    for k, reason in sorted(KNOWN.items()):
        print(f"known difference listed: {k}: {reason}")
    for _, msg in failures:
        print(msg)
    keep = bool(failures or a.keep)
    where = f"cases in {tmp}" if keep else "cases removed"
    print(f"{len(failures)} mismatch(es); {time.time() - t0:.1f}s; {where}")
    if not keep:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
