"""check_urdf is linear in the number of links; a Robot's per-thread data costs little.

Run ``.venv/bin/python benchmarks/bench_urdf.py`` (``make bench`` uses it). Two targets of
issue 13 (hardening), each timed in this process; not part of the test suite (tests never
assert timings):

1. :func:`scara_pin.model.check_urdf` on generated URDFs (in memory) of N and 4N links: the
   time ratio ≤ 5 (linear, with slack; the old check was quadratic in the links). The
   trees are chains of 50 links hanging from one base, so that 4N links stay within the depth
   limit (:data:`scara_pin.model.urdf_check.MAX_DEPTH`) and the count limit (5000 links).
   Timed as interleaved repetitions (N, 4N, N, 4N, …), the median ratio printed.
2. ``robot.data`` (a ``threading.local`` lookup behind a property, issue 13's thread safety)
   ≤ 0.3 µs a call more than reading a plain attribute (``robot.model``).
"""

from __future__ import annotations

import argparse
import statistics
import time
import timeit

import scara_pin as sp
from scara_pin.model import check_urdf

INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'


def tree_urdf(n_links: int, branch: int = 50) -> str:
    """A URDF of ``n_links`` links: a base and chains of ``branch`` revolute links hanging from it."""
    parts = ['<robot name="tree">', '<link name="base"/>']
    for i in range(1, n_links):
        parent = "base" if (i - 1) % branch == 0 else f"l{i - 1}"
        parts.append(f'<link name="l{i}">{INERTIAL}</link>')
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            '<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        )
    parts.append("</robot>")
    return "\n".join(parts)


def once(xml: str) -> float:
    start = time.perf_counter()
    check_urdf(xml=xml)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--links", type=int, default=1000, help="N, the smaller file's links (default 1000)")
    parser.add_argument("--repeat", type=int, default=5, help="interleaved repetitions (default 5)")
    args = parser.parse_args(argv)

    small, large = tree_urdf(args.links), tree_urdf(4 * args.links)
    once(small)  # imports (yourdfpy, lxml) and warm-up
    ts, tl, ratios = [], [], []
    for _ in range(args.repeat):
        ts.append(once(small))
        tl.append(once(large))
        ratios.append(tl[-1] / ts[-1])
    ratio = statistics.median(ratios)

    robot = sp.load_scara()
    assert robot.data is robot.data  # this thread's data exists from here on
    n = 1_000_000
    data = min(timeit.repeat("robot.data", globals={"robot": robot}, number=n, repeat=5)) / n
    plain = min(timeit.repeat("robot.model", globals={"robot": robot}, number=n, repeat=5)) / n
    extra = data - plain

    print(f"median of {args.repeat} interleaved repetitions")
    print(f"{'target':44} {'value':>10}  {'target':>8}")
    print("-" * 72)
    ms_small, ms_large = statistics.median(ts) * 1e3, statistics.median(tl) * 1e3
    print(
        f"{f'check_urdf, {4 * args.links} links / {args.links} links':44} {ratio:10.2f}  {'≤ 5':>8}  "
        f"{'PASS' if ratio <= 5 else 'MISS'}  ({ms_small:.0f} ms, {ms_large:.0f} ms)"
    )
    print(
        f"{'robot.data (per thread) − plain attribute':44} {extra * 1e6:8.3f}µs  {'≤ 0.3µs':>8}  "
        f"{'PASS' if extra <= 0.3e-6 else 'MISS'}  ({data * 1e9:.0f} ns, {plain * 1e9:.0f} ns)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
