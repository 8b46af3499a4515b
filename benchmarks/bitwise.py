"""Bit-for-bit comparison of two versions of the solver on the paper scenes.

Runs the coalescence and the break-up (oscillating drop) scenes at a small N with this tree and,
with ``--against REV``, with another git revision checked out in a temporary worktree (run in a
subprocess with that tree first on ``sys.path``), and compares the SHA-256 digest of every energy
series and of every snapshot field, the final state included. A refactor that changes no number
gives identical digests; any change of a single bit in any series shows up by name.

    python benchmarks/bitwise.py --against 48fe4d8            # N = 20, full scene lengths
    python benchmarks/bitwise.py --N 12 --t-end 1.0 2.0       # short: coalescence, break-up
    python benchmarks/bitwise.py --digest out.json            # this tree only: write digests
    python benchmarks/bitwise.py --against-reference --N 12 --t-end 1.0 6.0   # what CI runs

``--against-reference`` compares with the revision named on the first line of
benchmarks/bitwise_reference: the last commit whose numerics were accepted. A refactor keeps
them; a commit that changes numbers on purpose updates that file (and says why).

Prints the comparison; exits 1 when a digest differs (so it can run in CI), 0 otherwise.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

SCENES = ("coalescence", "oscillating-drop")
T_END = {"coalescence": 6.1, "oscillating-drop": 20.0}  # the default study's scene lengths
SNAPSHOTS = {"coalescence": 12, "oscillating-drop": 20}
REFERENCE = Path(__file__).resolve().parent / "bitwise_reference"


def digests(N, t_end, threads):
    """{scene: {variable: sha256 of its bytes}} for runs of this tree's rhodsph."""
    from rhodsph import cases, simulate

    out = {}
    for scene, te in zip(SCENES, t_end):
        run = simulate(cases.build(scene, N=N), t_end=te, snapshots=SNAPSHOTS[scene], threads=threads,
                       progress=False)
        d = {"status": run.attrs["status"], "n_steps": int(run.attrs["n_steps"])}
        for name in sorted(run.data_vars):
            if {"snapshot", "t_snap", "t"} & set(run[name].dims):  # "snapshot": runs of older revisions
                d[name] = hashlib.sha256(run[name].values.tobytes()).hexdigest()
        for name in ("x", "y", "u", "v", "rho"):  # the final state by itself
            d[f"final_{name}"] = hashlib.sha256(run[name].values[-1].tobytes()).hexdigest()
        d["E_tot_end"] = float(run["E_tot"].values[-1])
        out[scene] = d
    return out


def _other(rev, args):
    """Digests from revision ``rev``, run in a temporary worktree (its own numba cache)."""
    root = Path(__file__).resolve().parent.parent
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(root), "worktree", "add", "--detach", str(tree), rev],
                       check=True, capture_output=True)
        try:
            out = Path(tmp) / "digest.json"
            env = dict(os.environ, PYTHONPATH=str(tree / "src"))
            cmd = [sys.executable, str(Path(__file__).resolve()), "--N", str(args.N), "--threads",
                   str(args.threads), "--digest", str(out), "--t-end", *map(str, args.t_end)]
            subprocess.run(cmd, check=True, env=env)
            return json.loads(out.read_text())
        finally:
            subprocess.run(["git", "-C", str(root), "worktree", "remove", "--force", str(tree)],
                           check=False, capture_output=True)


def compare(a, b, label_a, label_b):
    """Lines naming each variable that differs; [] when all agree."""
    bad = []
    for scene in SCENES:
        for key in sorted(set(a[scene]) | set(b[scene])):
            if a[scene].get(key) != b[scene].get(key):
                bad.append(f"{scene}: {key} differs ({label_a} {a[scene].get(key)!r} vs {label_b} {b[scene].get(key)!r})")
    return bad


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--N", type=int, default=20)
    p.add_argument("--t-end", type=float, nargs=2, default=[T_END[s] for s in SCENES],
                   metavar=("COALESCENCE", "BREAKUP"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--against", help="git revision to compare with (run in a temporary worktree)")
    p.add_argument("--against-reference", action="store_true",
                   help="compare with the revision in benchmarks/bitwise_reference")
    p.add_argument("--reference", help="a digest JSON written earlier with --digest")
    p.add_argument("--digest", help="write this tree's digests to this JSON file and stop")
    args = p.parse_args(argv)
    if args.against_reference:
        ref = REFERENCE.read_text().split()[0]
        if ref == "self":
            print("benchmarks/bitwise_reference says this commit changes the numerics: comparison not run")
            return 0
        root = Path(__file__).resolve().parent.parent
        known = subprocess.run(["git", "-C", str(root), "cat-file", "-e", f"{ref}^{{commit}}"],
                               capture_output=True).returncode == 0
        if not known:
            print(f"reference revision {ref} is not in this clone (shallow?): comparison not run")
            return 0
        args.against = ref
    mine = digests(args.N, args.t_end, args.threads)
    if args.digest:
        Path(args.digest).write_text(json.dumps(mine, indent=1, sort_keys=True))
        return 0
    if args.against:
        other, label = _other(args.against, args), args.against
    elif args.reference:
        other, label = json.loads(Path(args.reference).read_text()), args.reference
    else:
        p.error("give --against REV, --reference FILE or --digest FILE")
    bad = compare(mine, other, "this tree", label)
    for scene in SCENES:
        print(f"{scene}: N = {args.N}, t_end = {args.t_end[SCENES.index(scene)]}, "
              f"{mine[scene]['n_steps']} steps, {len(mine[scene]) - 3} digests, status {mine[scene]['status']}")
    if bad:
        print("\n".join(bad))
        print(f"NOT bitwise identical: {len(bad)} of the digests differ")
        return 1
    print(f"bitwise identical to {label}: every energy series, every snapshot, the final state")
    return 0


if __name__ == "__main__":
    sys.exit(main())
