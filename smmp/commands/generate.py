"""``smmp generate FAMILY --seed N --out DIR [--count K]``: write generated problem folders.

Each scene goes to ``DIR/FAMILY-seed-N`` (so ``smmp plan FAMILY-seed-N`` finds it from
``DIR``); one line per folder. Families come from plugins (``smmp plugins`` lists them).
"""

from __future__ import annotations

from pathlib import Path

from smmp.errors import SmmpError


def register(sub) -> None:
    p = sub.add_parser("generate", help="write seeded problem folders of a scene family (door, drawer, ...)",
                       description="Sample a scene family with a seed, check the scene (collision-free start, "
                                   "task reachable in principle) and write it as a problem folder "
                                   "DIR/FAMILY-seed-N (scene.toml, URDFs, problem.pddl, README.md). "
                                   "Same seed, same bytes.")
    p.add_argument("family", help="scene family (see `smmp plugins`)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first scene (default 0)")
    p.add_argument("--count", type=int, default=1, help="scenes to write, seeds N..N+K-1 (default 1)")
    p.add_argument("--out", default=".", help="folder to write the problem folders into (default: here)")
    p.set_defaults(func=run)


def folder_name(family: str, seed: int) -> str:
    return f"{family}-seed-{seed}"


def run(args) -> int:
    from smmp.families import generate
    from smmp.registry import default_registry

    if args.count < 1:
        raise SmmpError(f"--count: must be at least 1, got {args.count}")
    if args.seed < 0:
        raise SmmpError(f"--seed: must be non-negative, got {args.seed}")
    family = default_registry().family(args.family, "generate")
    out = Path(args.out)
    for seed in range(args.seed, args.seed + args.count):
        g = generate(family, seed, out / folder_name(family.name, seed))
        tries = "" if g.samples == 1 else f" (sample {g.samples}; {len(g.rejected)} rejected)"
        print(f"{g.folder}{tries}")
    return 0
