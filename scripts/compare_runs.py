#!/usr/bin/env python
"""Two results folders, number by number: how many stored numbers differ, and how far.

  python scripts/compare_runs.py results/quick runs/quick      # your quick runs
  python scripts/compare_runs.py results/quick /path/to/other --bitwise

For every JSON file under the first folder that the second folder also holds (`run.json`
left out: it records timings, revisions and the machine), it prints the count of numbers,
how many differ, how many yes/no answers flip, and the largest and median relative
difference. `--bitwise` exits with status 1 if any number differs at all, so the script
answers "are these two runs the same, bit for bit?" (README, "Reproducibility").
"""
import argparse
import glob
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "tests"))
from comparison import is_number, read_leaves  # noqa: E402  (the tiers' own reading)


def relative(a, b):
    return abs(a - b) / max(abs(a), abs(b)) if a != b else 0.0


def compare_file(first, second):
    """`(numbers, differ, flips, [relative differences])` of one file in two runs."""
    a, b = read_leaves(first), read_leaves(second)
    numbers = [k for k in a if is_number(a[k])]
    differ = [k for k in numbers if a[k] != b.get(k)]
    flips = [k for k in a if isinstance(a[k], bool) and a[k] != b.get(k)]
    gaps = [relative(a[k], b[k]) for k in differ if is_number(b.get(k))]
    missing = len(set(a) ^ set(b))
    return len(numbers), len(differ) + missing, len(flips), gaps


def json_files(root):
    return sorted(os.path.relpath(p, root) for p in glob.glob(
        os.path.join(root, "**", "*.json"), recursive=True)
        if os.path.basename(p) != "run.json")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("first")
    parser.add_argument("second")
    parser.add_argument("--bitwise", action="store_true",
                        help="exit 1 if any number differs")
    args = parser.parse_args(argv)
    for folder in (args.first, args.second):
        if not os.path.isdir(folder):
            parser.exit(2, "compare_runs.py: error: %s is not a folder\n" % folder)
    shared = [f for f in json_files(args.first)
              if os.path.isfile(os.path.join(args.second, f))]
    if not shared:
        parser.exit(2, "compare_runs.py: error: %s and %s share no JSON file\n" % (
            args.first, args.second))
    differing = 0
    for name in shared:
        numbers, differ, flips, gaps = compare_file(os.path.join(args.first, name),
                                                    os.path.join(args.second, name))
        differing += differ
        print("%-44s %6d numbers, %5d differ, %d yes/no flips%s" % (
            name, numbers, differ, flips, ", max rel %.2g, median rel %.2g" % (
                max(gaps), statistics.median(gaps)) if gaps else ""))
    print("%d files compared: %s" % (len(shared), "bit for bit equal" if not differing
                                     else "%d numbers differ" % differing))
    return 1 if args.bitwise and differing else 0


if __name__ == "__main__":
    sys.exit(main())
