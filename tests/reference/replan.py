#!/usr/bin/env python3
"""Checks `nartplan replan` (SPEC 11a) and the mandated rendezvous of
Baselines B and C (SPEC 9, revised) against the independent reference
tests/reference/spec_eval.py, on a fixed, seeded set of random small
missions, the bundled environments and hand-made missions.

    python3 tests/reference/replan.py [--nartplan BIN] [--cases N] [--seed S] [--keep DIR] [-v]

BIN defaults to $NARTPLAN, else target/release/nartplan. Exits 1 on any
disagreement that is not listed in KNOWN, printing the case, both values
and the files (kept in DIR, or in a temporary directory left in place when
something fails).

Replans (plans made by `nartplan plan --budget <small>`, then `nartplan
replan M P --at S0 [--lost U ...] [--poc F] --json -q`), checked from SPEC
alone:

 1. the new plan's steps 0..=s0 are the current plan's, every UAV;
 2. a lost UAV's path ends at s0;
 3. every UAV's whole path energy is at most E0, the rest's (with its
    heading at s0) at most E0 minus the flown path's (SPEC 4's tolerance);
 4. `replan.before` / `replan.after` (J, E; penalty > 0 iff a rendezvous of
    the rest is missed) equal the reference's over the remainder mission
    (spec_eval.evaluate_rest: absolute steps, POC', VoM from the meeting
    at s0, tau = (s0 + L) / n_meetings);
 5. after.J >= before.J (up to the tolerances), and a rest that met every
    rendezvous is not replaced by one that misses one;
 6. `metrics` equal `nartplan eval` of the written plan, and the whole plan
    agrees with the reference (run.py's full check, series included).

Rendezvous: every plan of `nartplan plan` for Baselines B and C (env A and
B turned into B/C, random missions; budgets 1, 2, 10, 100, 1000; several
seeds) misses no rendezvous by the reference's count; hand-made missions
whose rendezvous cannot be met are refused before the search.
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
import tomllib

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run  # noqa: E402
import spec_eval  # noqa: E402

ROOT = run.ROOT

# Known differences: case name -> reason. Each is still run and printed; a
# listed case that agrees again is reported (so the list can shrink).
KNOWN = {
    # Empty. Listed here until the program was fixed: `nartplan plan`
    # refused missions whose rendezvous links can meet but no common cell
    # can (rdv-link-without-common-cell, rdv01-b1; its check asked for one
    # cell every UAV can reach at s_k, SPEC 9 asks for a usable link between
    # every pair), and `replan` refused rests that met every rendezvous
    # (rdv-witness-replan-at0, case021-at13-lost).
}
# run.check (the whole-plan comparison) consults run.KNOWN: share the list.
run.KNOWN = KNOWN


def ulp32(x):
    """The f32 ulp of |x| (x a normal f32 value)."""
    e = math.frexp(abs(x))[1] - 1     # 2^e <= |x| < 2^(e+1)
    return 2.0 ** (e - 23)


def energy_tolerance(m, moves):
    """SPEC 4: a path is valid up to 2 (moves + 1) ulp(E0) over E0 (f32)."""
    return 2 * (moves + 1) * ulp32(m.budget)


def program(binary, *args):
    r = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr.strip()


class Checker:
    def __init__(self, binary, tmp, verbose):
        self.binary, self.tmp, self.verbose = binary, tmp, verbose
        self.counts = collections.Counter()
        self.failures = []      # (case, message)
        self.notes = []         # messages worth reading, not failures
        self.messages = {}      # kind of refusal -> (first case, its message)
        self.seen = set()       # cases that agreed or disagreed (for KNOWN)

    def path(self, name):
        return os.path.join(self.tmp, name.replace("/", "_"))

    def fail(self, case, bad, files):
        """Record the disagreements `bad` [(what, reference, nartplan)] of a
        case (or list it as known)."""
        self.seen.add(case)
        lines = [f"{case}: {' '.join(files)}"]
        lines += [f"    {k}: reference {a!r}, nartplan {b!r}" for k, a, b in bad]
        if case in KNOWN:
            print(f"known difference ({KNOWN[case]}) " + "\n".join(lines))
            self.counts["known"] += 1
        else:
            self.failures.append((case, "MISMATCH " + "\n".join(lines)))

    def agreed(self, case):
        self.seen.add(case)
        if case in KNOWN:
            print(f"known difference {case} now AGREES: remove it from KNOWN ({KNOWN[case]})")

    # -----------------------------------------------------------------------
    # Planning
    # -----------------------------------------------------------------------

    def plan(self, case, mpath, budget, seed, chains=None):
        """`nartplan plan`; returns the plan file's path, or None (refused:
        the message is returned as the second value)."""
        ppath = self.path(case + ".plan.json")
        extra = ["--chains", chains] if chains else []
        rc, out, err = program(self.binary, "plan", mpath, "--budget", budget, "--seed", seed,
                               "--threads", 1, "-q", "-o", ppath, *extra)
        if rc != 0:
            return None, err
        return ppath, None

    # -----------------------------------------------------------------------
    # Replans (SPEC 11a)
    # -----------------------------------------------------------------------

    def replan(self, case, mpath, ppath, s0, lost=(), poc=None, budget=500, seed=0, chains=None,
               expect_refusal=None):
        """Run one replan and check it (items 1-6 of the module doc)."""
        m = spec_eval.load_mission(mpath)
        cur = spec_eval.load_plan(ppath, m)
        args = ["replan", mpath, ppath, "--at", s0, "--seed", seed, "--budget", budget, "--threads", 1]
        if lost:
            args += ["--lost", *lost]
        if poc:
            args += ["--poc", poc]
        if chains:
            args += ["--chains", chains]
        rc, out, err = program(self.binary, *args, "--json", "-q")
        # A UAV whose path ends before s0 has landed: not in the rest (like a
        # lost one, SPEC 11a's "flying or lost"), its path unchanged.
        landed = [u for u, p in enumerate(cur["uav"]) if len(p) <= s0 and u not in lost]
        if expect_refusal is not None:
            # SPEC 11a does not say what a replan at a step where no UAV
            # flies, or with every UAV lost, returns: the program refuses.
            if rc == 0:
                self.notes.append(f"{case}: replan accepted ({expect_refusal}); not checked")
            else:
                self.counts[f"replan refused: {expect_refusal}"] += 1
                self.messages.setdefault(expect_refusal, (case, err))
            return
        self.counts["replans"] += 1
        files = [mpath, ppath] + ([poc] if poc else [])
        cmd = f"nartplan {' '.join(map(str, args))} --json -q"
        if rc != 0:
            # The current plan's rest is an answer SPEC 11a allows (steps up
            # to s0 unchanged, energy within E0): unless it misses a
            # rendezvous of the rest, nothing justifies a refusal.
            ref_b = spec_eval.evaluate_rest(m, cur, None, s0, lost,
                                            spec_eval.load_mission(poc).poc if poc else None)
            why = (f"the current rest misses {ref_b['missed']} rendezvous" if ref_b["missed"] else
                   "the current rest is a valid answer and misses no rendezvous "
                   f"(rendezvous of the rest: {[x for x in ref_b['rendezvous_steps'] if x > s0]}, "
                   "SPEC 9 counts the UAVs in the mission only)")
            self.fail(case, [("replan", f"a new plan ({why})", err), ("command", "", cmd)], files)
            return
        npath = self.path(case + ".new.plan.json")
        with open(npath, "w") as f:
            f.write(out)
        files.append(npath)
        doc = json.loads(out)
        rp = doc["replan"]
        bad = []
        if rp.get("s0") != s0 or sorted(rp.get("lost", [])) != sorted(lost):
            bad.append(("replan.s0/lost", (s0, sorted(lost)), (rp.get("s0"), rp.get("lost"))))
        if rp.get("landed", []) != landed:
            bad.append(("replan.landed", landed, rp.get("landed")))
        if landed:
            self.counts["replans with a UAV landed before s0"] += 1
        try:
            new = spec_eval.load_plan(npath, m)
        except spec_eval.Invalid as e:
            self.failures.append((case, f"MISMATCH {case}: the new plan is not a plan: {e}\n    {cmd}"))
            return
        n_uav = len(cur["uav"])
        if len(new["uav"]) != n_uav:
            self.failures.append((case, f"MISMATCH {case}: {len(new['uav'])} UAV paths, {n_uav} before"))
            return

        # 1. Steps up to s0 unchanged, every UAV.
        for u in range(n_uav):
            if new["uav"][u][: s0 + 1] != cur["uav"][u][: s0 + 1]:
                bad.append((f"uav{u} steps 0..={s0}", cur["uav"][u][: s0 + 1], new["uav"][u][: s0 + 1]))
        # 2. A lost UAV's path ends at s0; a landed one's is unchanged.
        for u in lost:
            want = min(s0 + 1, len(cur["uav"][u]))
            if len(new["uav"][u]) != want:
                bad.append((f"lost uav{u} path length", want, len(new["uav"][u])))
        for u in landed:
            if new["uav"][u] != cur["uav"][u]:
                bad.append((f"landed uav{u} path", cur["uav"][u], new["uav"][u]))
        # 3. Energy (SPEC 4, 11a): the whole path within E0; the rest, with
        # its heading at s0 (the turn of its first move), within E0 minus
        # the flown path's energy.
        for u in range(n_uav):
            try:
                me = spec_eval.move_energies(m, new["uav"][u])
            except spec_eval.Invalid as e:
                bad.append((f"uav{u} path", "adjacent cells", str(e)))
                continue
            tol = energy_tolerance(m, len(me))
            whole, flown, rest = sum(me), sum(me[:s0]), sum(me[s0:])
            if whole > m.budget + tol:
                bad.append((f"uav{u} energy", f"<= E0 {m.budget} (+{tol:.2g})", whole))
            if rest > m.budget - flown + tol:
                bad.append((f"uav{u} energy of the rest", f"<= E0 - flown = {m.budget - flown}", rest))
            self.counts["UAV paths checked"] += 1

        # 4. J over the rest, before and after.
        upd = spec_eval.load_mission(poc).poc if poc else None
        ref_b = spec_eval.evaluate_rest(m, cur, None, s0, lost, upd)
        ref_a = spec_eval.evaluate_rest(m, cur, new, s0, lost, upd)
        ambiguous = ref_b["ambiguous"] or ref_a["ambiguous"]
        for side, ref in (("before", ref_b), ("after", ref_a)):
            got = rp.get(side, {})
            if got.get("J") is None or abs(ref["J"] - got["J"]) > ref["J_tol"]:
                bad.append((f"{side}.J", ref["J"], got.get("J")))
            if got.get("E") is None or abs(ref["E"] - got["E"]) > spec_eval.TOL_REL * max(ref["E"], 1e-12) + 1e-9:
                bad.append((f"{side}.E", ref["E"], got.get("E")))
            if m.rendezvous and (ref["missed"] > 0) != (got.get("penalty", 0.0) > 0):
                bad.append((f"{side}.penalty > 0 (a rendezvous of the rest missed)",
                            f"missed {ref['missed']}", got.get("penalty")))
        # 5. Never worse (SPEC 11a), and no rendezvous lost (SPEC 9).
        tol = ref_a["J_tol"] + ref_b["J_tol"]
        if not (m.rendezvous and ref_b["missed"]):
            if ref_a["J"] < ref_b["J"] - tol:
                bad.append(("after.J >= before.J", f"before {ref_b['J']!r}", f"after {ref_a['J']!r}"))
        else:
            # SPEC 11a promises "never worse by J", SPEC 9 that "any plan
            # meeting all rendezvous beats any plan that misses one". From a
            # current rest that misses one they conflict; the reference
            # takes SPEC 9's side (the rendezvous are "a requirement"): the
            # optimised score J - penalty is never worse, J may drop.
            self.counts["replans from a rest missing a rendezvous (score checked, not J)"] += 1
            pa, pb = rp["after"].get("penalty", 0.0), rp["before"].get("penalty", 0.0)
            if ref_a["J"] - pa < ref_b["J"] - pb - tol - spec_eval.TOL_REL * (pa + pb):
                bad.append(("after.J - after.penalty >= before.J - before.penalty",
                            f"before {ref_b['J']!r} - {pb!r}", f"after {ref_a['J']!r} - {pa!r}"))
            if ref_a["J"] < ref_b["J"] - tol:
                self.counts["replans from a rest missing a rendezvous: J lower"] += 1
            if ref_a["missed"]:
                self.counts["replans from a rest missing a rendezvous: the new rest misses some too"] += 1
                self.notes.append(f"{case}: the new rest misses {ref_a['missed']} rendezvous of "
                                  f"{[x for x in ref_a['rendezvous_steps'] if x > s0]} (the current rest "
                                  f"{ref_b['missed']}); J {ref_b['J']:.6g} -> {ref_a['J']:.6g}")
        if m.rendezvous and ref_b["missed"] == 0 and ref_a["missed"] > 0:
            bad.append(("rendezvous of the rest missed (the current rest met them)", 0, ref_a["missed"]))
        if m.rendezvous:
            self.counts["replans with rendezvous in the rest"] += bool(
                [x for x in ref_a["rendezvous_steps"] if x > s0])
        if abs(ref_a["J"] - ref_b["J"]) <= ref_a["J_tol"] + ref_b["J_tol"]:
            self.counts["replans: after = before"] += 1
        # 6. metrics == eval of the written plan (the program's own
        # consistency), then the whole plan against the reference.
        got, err = spec_eval.run_program(self.binary, mpath, npath)
        if got is None:
            bad.append(("nartplan eval of the new plan", "accepted", err))
        else:
            for k, v in got.items():
                if doc["metrics"].get(k) != v:
                    bad.append((f"metrics.{k} (replan) vs eval", v, doc["metrics"].get(k)))
        if lost:
            self.counts["replans with --lost"] += 1
        if poc:
            self.counts["replans with --poc"] += 1
        if s0 == 0:
            self.counts["replans at s0 = 0"] += 1
        if s0 == min(len(p) for p in cur["uav"]) - 1:
            self.counts["replans at the last step every UAV flies"] += 1
        if bad:
            if ambiguous:
                s, i, j, margin = ambiguous[0]
                self.notes.append(f"ambiguous {case} (a link within tolerance of its threshold, step {s} "
                                  f"agents {i}-{j} margin {margin:.3g}): " + "; ".join(map(str, bad)))
            else:
                self.fail(case, bad + [("command", "", cmd)], files)
        else:
            self.agreed(case)
            if self.verbose:
                print(f"ok {case} s0 {s0} lost {list(lost)} before {ref_b['J']:.6g} after {ref_a['J']:.6g}")
        before = len(self.failures)
        run.check(case + "-whole", mpath, npath, self.binary, self.counts, self.failures, self.verbose, self.tmp)
        if len(self.failures) > before:
            self.failures[-1] = (case, self.failures[-1][1] + f"\n    {cmd}")

    # -----------------------------------------------------------------------
    # Rendezvous (SPEC 9, 14)
    # -----------------------------------------------------------------------

    def rendezvous_plan(self, case, mpath, budget, seed, chains=None):
        """Plan a Baseline B/C mission: the reference must count no missed
        rendezvous. Returns None, or for a refusal (message, witnessed):
        a witness plan (if `witness` finds one, checked by run.check too)
        shows the refusal wrong and is recorded as a disagreement here."""
        ppath, err = self.plan(case, mpath, budget, seed, chains)
        m = spec_eval.load_mission(mpath)
        if ppath is None:
            w = witness(m)
            if w is not None:
                wpath = self.path(case + ".witness.plan.json")
                with open(wpath, "w") as f:
                    f.write(plan_json(m, w))
                self.fail(case, [("plan", "a plan: the witness meets every rendezvous, every UAV flying", err)],
                          [mpath, wpath])
                run.check(case + "-witness", mpath, wpath, self.binary, self.counts, self.failures,
                          self.verbose, self.tmp)
                return err, True
            return err, False
        ref = spec_eval.evaluate(m, spec_eval.load_plan(ppath, m), knowledge=False)
        with open(ppath) as f:
            doc = json.load(f)
        self.counts["rendezvous plans"] += 1
        self.counts["rendezvous steps checked"] += len(ref["rendezvous_steps"])
        bad = []
        if ref["missed"] != 0:
            bad.append(("missed rendezvous", ref["missed"], doc.get("missed_rendezvous")))
        if doc.get("missed_rendezvous") != ref["missed"]:
            bad.append(("missed_rendezvous of the plan file", ref["missed"], doc.get("missed_rendezvous")))
        if bad:
            if ref["ambiguous"]:
                self.notes.append(f"ambiguous {case}: " + "; ".join(map(str, bad)))
            else:
                self.fail(case, bad + [("command", "", f"plan --budget {budget} --seed {seed}")],
                          [mpath, ppath])
        else:
            self.agreed(case)
        return None


# ---------------------------------------------------------------------------
# Missions
# ---------------------------------------------------------------------------

def witness(m):
    """A simple plan that may meet every rendezvous of a Baseline B/C
    mission: every UAV heads for the valid cell nearest the centroid of the
    fixed starts (free UAVs start there) and then flies to and fro beside
    it, until the last rendezvous step or its energy ends. Returns the plan
    (spec_eval's form) if the reference finds it valid, with every UAV in
    the mission at every rendezvous step and no rendezvous missed, else None."""
    steps = spec_eval.rendezvous_steps(m)
    if not steps:
        return None
    uavs = [a for a in m.agents if a["kind"] == "uav"]
    fixed = [spec_eval.cell_of(m, a["start"]) for a in uavs if a["start"] is not None]
    pts = [spec_eval.centre(m, c) for c in fixed] or [(m.W * m.cell_m / 2, m.H * m.cell_m / 2)]
    tx, ty = sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts)

    def dist(c):
        x, y = spec_eval.centre(m, c)
        return math.hypot(x - tx, y - ty)
    target = min((c for c in range(m.W * m.H) if m.valid[c]), key=lambda c: (dist(c), c))
    paths = []
    for a in uavs:
        c = spec_eval.cell_of(m, a["start"]) if a["start"] is not None else target
        path = [c]
        while len(path) <= steps[-1]:
            nbs = [nb for nb, _ in spec_eval.neighbours(m, c, m.valid)]
            if not nbs:
                break
            nb = min(nbs, key=lambda n: (dist(n), n))
            if spec_eval.path_energy(m, path + [nb]) > m.budget - 1e-6 * m.budget:
                break
            path.append(nb)
            c = nb
        paths.append(path)
    plan = {"uav": paths, "static-ee": [], "mobile-ee": []}
    try:
        ref = spec_eval.evaluate(m, plan, knowledge=False)
    except spec_eval.Invalid:
        return None
    if ref["missed"] or min(len(p) for p in paths) <= steps[-1]:
        return None
    return plan


def plan_json(m, plan):
    return json.dumps({"format": "nartplan-plan", "version": 1, "agents": [
        {"name": f"uav{i}", "kind": "uav", "cells": [[c % m.W, c // m.W] for c in p]}
        for i, p in enumerate(plan["uav"])]})

def with_use_case(path, use_case):
    """A bundled environment's text with another use case: the explicit
    w1, w2, role_based, reward and radio mode of the file are dropped, so
    that the use case's own values (SPEC 14) apply."""
    out, section = [], None
    with open(path) as f:
        lines = f.read().splitlines()
    for ln in lines:
        st = ln.strip()
        if st.startswith("["):
            section = st
        key = st.split("=")[0].strip() if "=" in st and not st.startswith("#") else None
        if section == "[cooperation]" and key in ("w1", "w2", "role_based", "reward"):
            continue
        if section == "[radio]" and key == "mode":
            continue
        if section == "[cooperation]" and key == "use_case":
            ln = f'use_case = "{use_case}"'
        out.append(ln)
    return "\n".join(out) + "\n"


def with_poc(mpath, rng):
    """The mission file's text with another POC map (a table, total kept
    below 1): the updated prior of `replan --poc`."""
    with open(mpath, "rb") as f:
        t = tomllib.load(f)
    W, H = t["grid"]["width"], t["grid"]["height"]
    hot = (rng.randrange(W), rng.randrange(H))
    vals = [[round(rng.uniform(0, 1) + (3.0 if (x, H - 1 - r) == hot else 0.0), 3) for x in range(W)]
            for r in range(H)]
    t["poc"] = {"kind": "table", "total": round(rng.uniform(0.1, 0.9), 4), "values": vals}
    agents = t.pop("agent", [])
    return run.toml_text(t, agents)


W1 = run.toml_text({"grid": {"width": 8, "height": 3, "cell_m": 200.0}, "energy": {"budget": 120.0},
                    "cooperation": {"use_case": "baseline-c"}},
                   [{"kind": "uav", "start": [0, 1]}, {"kind": "uav", "start": [4, 1]}])
W1_WITNESS = json.dumps({"format": "nartplan-plan", "version": 1, "agents": [
    {"name": "uav0", "kind": "uav", "cells": [[0, 1], [1, 1], [2, 1], [3, 1], [4, 1], [5, 1]]},
    {"name": "uav1", "kind": "uav", "cells": [[4, 1], [3, 1], [2, 1], [2, 2], [3, 2]]}]})


def hand_made():
    """Missions whose rendezvous cannot be met, and one whose rendezvous
    steps lie beyond what E0 allows: (name, text, expect) with expect
    "refused" or "accepted"."""
    def mission(grid, coop, agents, energy=None):
        return run.toml_text({"grid": grid, "energy": energy, "cooperation": coop}, agents)
    uav = {"kind": "uav"}
    wall = ["....#...."] * 5
    return [
        # Baseline B links up to 10 m: UAVs 12.5 m apart in altitude never link.
        ("rdv-altitude", mission({"width": 6, "height": 6, "cell_m": 200.0, "altitude_step_m": 12.5},
                                 {"use_case": "baseline-b"}, [uav, uav]), "refused"),
        # Fixed starts 39 cells (7.8 km) apart: 17 steps each close 34 cells at most.
        ("rdv-far-starts", mission({"width": 40, "height": 3, "cell_m": 200.0}, {"use_case": "baseline-c"},
                                   [{"kind": "uav", "start": [0, 1]}, {"kind": "uav", "start": [39, 1]}]),
         "refused"),
        # Fixed starts on either side of a wall of no-fly cells.
        ("rdv-wall", mission({"width": 9, "height": 5, "cell_m": 200.0, "valid": wall},
                             {"use_case": "baseline-b"},
                             [{"kind": "uav", "start": [0, 2]}, {"kind": "uav", "start": [8, 2]}]), "refused"),
        # Baseline C, fixed starts 4 cells (800 m) apart, 5 moves of energy:
        # T_R = 1, rendezvous at steps 1-4. No cell is one move from both
        # starts, but after one move each the UAVs are 400 m apart, within
        # the 802.11g range (~444 m): WITNESS is a plan meeting all four.
        ("rdv-link-without-common-cell", W1, "accepted"),
        # A 1 x 3 corridor where every move after the first turns by 180
        # degrees at 1 unit per degree: no UAV reaches step 34 (s_2), so
        # no UAV is in the mission there; SPEC 9 counts the UAVs "in the
        # mission" only, so such a rendezvous is not missed.
        ("rdv-beyond-energy", mission({"width": 1, "height": 3, "cell_m": 200.0}, {"use_case": "baseline-c"},
                                      [uav, uav], energy={"budget": 2000.0, "per_metre": 0.1164,
                                                          "per_degree": 1.0}), "accepted"),
    ]


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("--nartplan", default=os.environ.get("NARTPLAN",
                                                         os.path.join(ROOT, "target", "release", "nartplan")))
    ap.add_argument("--cases", type=int, default=76, help="random missions replanned (default 76)")
    ap.add_argument("--seed", type=int, default=20261225)
    ap.add_argument("--keep", help="write the cases here and keep them")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args(argv)
    if not os.access(a.nartplan, os.X_OK):
        print(f"nartplan binary {a.nartplan} not found: build it (cargo build --release -p nartplan-cli) "
              "or pass --nartplan / set NARTPLAN", file=sys.stderr)
        return 2
    t0 = time.time()
    tmp = a.keep or tempfile.mkdtemp(prefix="nartplan-replan-")
    os.makedirs(tmp, exist_ok=True)
    ck = Checker(a.nartplan, tmp, a.verbose)
    rng = random.Random(a.seed)
    ex = os.path.join(ROOT, "examples")
    env = {e: os.path.join(ex, f"env-{e}.toml") for e in "ab"}

    # --- Replans of the bundled plans (MUG, 16 x 16, 80-odd steps).
    for e in "ab":
        mp, pp = env[e], os.path.join(ex, f"env-{e}.plan.json")
        n = min(len(p) for p in spec_eval.load_plan(pp, spec_eval.load_mission(mp))["uav"])
        for s0, lost, poc in ((0, (), None), (30, (1,), None), (17, (0, 2), None), (40, (), env["b" if e == "a" else "a"]),
                              (n - 1, (), None)):
            ck.replan(f"env-{e}-at{s0}-lost{''.join(map(str, lost))}{'-poc' if poc else ''}", mp, pp, s0,
                      lost, poc, budget=1000, seed=s0)
        ck.replan(f"env-{e}-none-flying", mp, pp, n, expect_refusal="no UAV flying at s0")
        ck.replan(f"env-{e}-all-lost", mp, pp, 10, (0, 1, 2), expect_refusal="every UAV lost")

    # --- Env A and B as Baselines B and C: plans (rendezvous) and replans.
    for e in "ab":
        for uc in ("baseline-b", "baseline-c"):
            mp = ck.path(f"env-{e}-{uc}.toml")
            with open(mp, "w") as f:
                f.write(with_use_case(env[e], uc))
            for budget in (1, 2, 10, 100, 1000):
                for seed in (0, 1, 2):
                    chains = 3 if seed == 2 else None
                    case = f"env-{e}-{uc}-b{budget}-s{seed}"
                    refused = ck.rendezvous_plan(case, mp, budget, seed, chains)
                    if refused and not refused[1]:
                        ck.failures.append((case, f"MISMATCH {case}: nartplan plan refused a mission whose "
                                                  f"rendezvous can be met: {refused[0]}"))
            # The bundled MUG plan as the current plan of a B/C mission: a
            # current rest that misses rendezvous (a penalty).
            for s0 in (0, 10):
                ck.replan(f"env-{e}-{uc}-mugplan-at{s0}", mp, os.path.join(ex, f"env-{e}.plan.json"), s0,
                          budget=1000, seed=s0)
            pp = ck.path(f"env-{e}-{uc}-b1000-s0.plan.json")
            if os.path.exists(pp):
                for s0, lost in ((17, ()), (20, (1,)), (50, (0,))):
                    ck.replan(f"env-{e}-{uc}-at{s0}-lost{''.join(map(str, lost))}", mp, pp, s0, lost,
                              budget=500, seed=s0)

    # --- Random missions: every use case (run.py's generator), a plan of
    # the planner with a small budget, three replans each.
    for k in range(a.cases):
        scen = run.SCENARIOS[k % len(run.SCENARIOS)]
        text, walk = run.gen_case(rng, scen)
        case = f"case{k:03d}"
        mp = ck.path(case + ".toml")
        with open(mp, "w") as f:
            f.write(text)
        try:
            m = spec_eval.load_mission(mp)
        except spec_eval.OutOfScope as e:
            ck.counts["out of scope"] += 1
            print(f"out of scope {case}: {e}")
            continue
        budget = rng.choice([100, 300, 1000, 3000])
        if m.rendezvous:
            refused = ck.rendezvous_plan(case, mp, budget, k)
            if refused:
                if not refused[1]:
                    ck.counts["rendezvous missions refused (no witness)"] += 1
                    ck.notes.append(f"{case}: plan refused, no witness found: {refused[0]}")
                continue
            pp = ck.path(case + ".plan.json")
        else:
            pp, err = ck.plan(case, mp, budget, k, rng.choice([None, 2]))
            if pp is None:
                ck.failures.append((case, f"MISMATCH {case}: nartplan plan refused: {err}"))
                continue
        cur = spec_eval.load_plan(pp, m)
        lens = [len(p) for p in cur["uav"]]
        last = min(lens) - 1               # the last step every UAV is flying
        n_uav = len(lens)
        steps = sorted({0, last, rng.randint(0, last)})
        for j, s0 in enumerate(steps):
            lost = ()
            if n_uav > 1 and (j + k) % 2 == 0:
                lost = tuple(sorted(rng.sample(range(n_uav), rng.randint(1, n_uav - 1))))
            poc = None
            if rng.random() < 0.25:
                poc = ck.path(f"{case}-poc{j}.toml")
                with open(poc, "w") as f:
                    f.write(with_poc(mp, rng))
            ck.replan(f"{case}-at{s0}-lost{''.join(map(str, lost))}{'-poc' if poc else ''}", mp, pp, s0, lost,
                      poc, budget=rng.choice([50, 300, 1000]), seed=k + j, chains=rng.choice([None, None, 2]))
        if m.rendezvous:
            # The generator's random walks miss rendezvous: a current rest
            # with a penalty (SPEC 9: a plan meeting them beats any missing).
            wp = ck.path(case + "-walk.plan.json")
            with open(wp, "w") as f:
                f.write(walk)
            wlast = min(len(p) for p in spec_eval.load_plan(wp, m)["uav"]) - 1
            for s0 in sorted({0, wlast // 2}):
                ck.replan(f"{case}-walk-at{s0}", mp, wp, s0, budget=1000, seed=k)
        if max(lens) - 1 > last:
            ck.replan(f"{case}-landed", mp, pp, max(lens) - 1)

    # --- More random Baseline B/C missions, budgets 1 to 1000.
    for k in range(12):
        scen = ("baseline-b", {}) if k % 2 == 0 else ("baseline-c", {})
        text, _ = run.gen_case(rng, scen)
        case = f"rdv{k:02d}"
        mp = ck.path(case + ".toml")
        with open(mp, "w") as f:
            f.write(text)
        for budget in (1, 2, 10, 100, 1000):
            refused = ck.rendezvous_plan(f"{case}-b{budget}", mp, budget, k + budget)
            if refused:
                if not refused[1]:
                    ck.counts["rendezvous missions refused (no witness)"] += 1
                    ck.notes.append(f"{case}: plan refused, no witness found: {refused[0]}")
                break

    # --- Hand-made: rendezvous that cannot be met are refused before the search.
    for name, text, expect in hand_made():
        mp = ck.path(name + ".toml")
        with open(mp, "w") as f:
            f.write(text)
        ppath = ck.path(name + ".plan.json")
        rc, out, err = program(a.nartplan, "plan", mp, "--budget", 1000, "-q", "-o", ppath)
        if expect == "refused":
            if witness(spec_eval.load_mission(mp)) is not None:
                ck.failures.append((name, f"{name}: the reference's witness meets the rendezvous: fix the case"))
            if rc == 0 or os.path.exists(ppath) or "rendezvous" not in err:
                ck.fail(name, [("plan", "refused before the search, naming the rendezvous",
                                f"exit {rc}, plan file {'written' if os.path.exists(ppath) else 'absent'}: {err}")],
                        [mp])
            else:
                ck.counts["hand-made refused"] += 1
                ck.messages.setdefault(name, (name, err))
        else:
            if rc != 0:
                ck.fail(name, [("plan", "a plan (the rendezvous can be met)", err)], [mp])
            else:
                os.remove(ppath)
                ck.rendezvous_plan(name, mp, 1000, 0)
                ck.counts["hand-made accepted"] += 1
    # The witness of rdv-link-without-common-cell meets every rendezvous
    # (the reference's count), and a replan of it at s0 = 0 has its rest.
    mp, wp = ck.path("rdv-link-without-common-cell.toml"), ck.path("rdv-witness.plan.json")
    with open(wp, "w") as f:
        f.write(W1_WITNESS)
    m = spec_eval.load_mission(mp)
    ref = spec_eval.evaluate(m, spec_eval.load_plan(wp, m), knowledge=False)
    if ref["missed"] != 0 or ref["rendezvous_steps"] != [1, 2, 3, 4]:
        ck.failures.append(("rdv-witness", f"the witness misses {ref['missed']} of {ref['rendezvous_steps']}"))
    run.check("rdv-witness", mp, wp, a.nartplan, ck.counts, ck.failures, a.verbose, tmp)
    ck.replan("rdv-witness-replan-at0", mp, wp, 0, budget=300)

    print()
    print("counts: " + ", ".join(f"{k} {v}" for k, v in sorted(ck.counts.items())))
    print("what the whole plans exercise: " + ", ".join(f"{k} {v}" for k, v in sorted(run.shape.items())))
    for kind, (case, msg) in ck.messages.items():
        print(f"refusal, {kind} (first: {case}): {msg}")
    for n in ck.notes:
        print("note: " + n)
    for k, reason in sorted(KNOWN.items()):
        print(f"known difference listed: {k}: {reason}")
        if k not in ck.seen:
            print(f"known difference {k} was NOT RUN (the generator changed?): update KNOWN")
    for _, msg in ck.failures:
        print(msg)
    keep = bool(ck.failures or a.keep)
    where = f"cases in {tmp}" if keep else "cases removed"
    print(f"{len(ck.failures)} mismatch(es); {time.time() - t0:.1f}s; {where}")
    if not keep:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if ck.failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
