#!/usr/bin/env python3
"""Triangle-shaped tireworld problems (Little and Thiebaux, "Probabilistic Planning vs
Replanning", ICAPS 2007 workshop; the IPPC-2008 domain `triangle-tire`), in PPDDL.

usage: tools/triangle-tireworld.py N [--flat P] [--no-reward]

The map is a triangle of 2N+1 rows of locations l-ROW-COL, row r holding 2N+2-r of them.
The car starts at l-1-1 and must reach l-1-(2N+1), the other end of row 1. Every move gets a
flat tyre with probability P (default 0.5); a flat car moves no more unless it changes to a
spare it carries, and it carries one only after loading it where one lies.

- Row 1 is the short road, 2N moves, with no spare anywhere on it.
- From an odd row r the car can go along it (l-r-c to l-r-(c+1)), down to every location of
  the row below (l-r-c to l-(r+1)-c) and from there up again one step on (l-(r+1)-c to
  l-r-(c+1)); from an even row only the odd columns lead down, and back.
- Every location of an even row has a spare, and so have both ends of every odd row below
  the first (the last row's one location has two, as in the competition's files).

So the road down the left side and up along the long side passes spares all the way: a
policy that loads one wherever it can reaches the goal with probability 1, where the short
road reaches it with (1 - P)^(2N - 1). That is what makes the family "probabilistically
interesting": the shortest plan of the all-outcomes determinisation is the trap.

The problem comes with the domain in one file, and `(:goal-reward 100)` and `(:metric
maximize (reward))` as the competition wrote them (`--no-reward`: the goal alone).
"""
import sys


def locations(n):
    rows = 2 * n + 1
    return [(r, c) for r in range(1, rows + 1) for c in range(1, rows + 2 - r)]


def roads(n):
    rows = 2 * n + 1
    length = lambda r: rows + 1 - r
    out = []
    for r in range(1, rows + 1):
        if r % 2 == 1:
            out += [((r, c), (r, c + 1)) for c in range(1, length(r))]
            if r < rows:
                for c in range(1, length(r + 1) + 1):
                    out += [((r, c), (r + 1, c)), ((r + 1, c), (r, c + 1))]
        elif r < rows:
            for c in range(1, length(r + 1) + 1, 2):
                out += [((r, c), (r + 1, c)), ((r + 1, c), (r, c + 1))]
    return out


def spares(n):
    rows = 2 * n + 1
    out = []
    for r, c in locations(n):
        last = rows + 1 - r
        if r % 2 == 0 or (r > 1 and c in (1, last)):
            out.append((r, c))
    return out


def name(loc):
    return "l-%d-%d" % loc


def problem(n, flat, reward):
    rows = 2 * n + 1
    lines = [
        "; Triangle tireworld of size %d (tools/triangle-tireworld.py %d%s): %d rows, the short"
        % (n, n, "" if flat == 0.5 else " --flat %g" % flat, rows),
        "; road 2N = %d moves long with no spare, the long road with spares all the way."
        % (2 * n),
        "(define (domain triangle-tire)",
        "  (:requirements :typing :strips :probabilistic-effects%s)"
        % (" :rewards" if reward else ""),
        "  (:types location)",
        "  (:predicates (vehicle-at ?loc - location) (spare-in ?loc - location)",
        "               (road ?from - location ?to - location) (not-flattire) (hasspare))",
        "  (:action move-car",
        "    :parameters (?from - location ?to - location)",
        "    :precondition (and (vehicle-at ?from) (road ?from ?to) (not-flattire))",
        "    :effect (and (vehicle-at ?to) (not (vehicle-at ?from))",
        "                 (probabilistic %g (not (not-flattire)))))" % flat,
        "  (:action loadtire",
        "    :parameters (?loc - location)",
        "    :precondition (and (vehicle-at ?loc) (spare-in ?loc))",
        "    :effect (and (hasspare) (not (spare-in ?loc))))",
        "  (:action changetire",
        "    :precondition (hasspare)",
        "    :effect (and (not (hasspare)) (not-flattire))))",
        "",
        "(define (problem triangle-tire-%d)" % n,
        "  (:domain triangle-tire)",
        "  (:objects %s - location)" % " ".join(name(l) for l in locations(n)),
        "  (:init (vehicle-at l-1-1) (not-flattire)",
    ]
    lines += ["    (road %s %s)" % (name(a), name(b)) for a, b in roads(n)]
    lines += ["    (spare-in %s)" % name(l) for l in spares(n)]
    lines[-1] += ")"
    lines.append("  (:goal (vehicle-at l-1-%d))" % rows)
    if reward:
        lines += ["  (:goal-reward 100)", "  (:metric maximize (reward)))"]
    else:
        lines[-1] += ")"
    return "\n".join(lines) + "\n"


def main(argv):
    args = list(argv)
    flat, reward = 0.5, True
    if "--no-reward" in args:
        args.remove("--no-reward")
        reward = False
    if "--flat" in args:
        i = args.index("--flat")
        try:
            flat = float(args[i + 1])
        except (IndexError, ValueError):
            sys.exit("triangle-tireworld: --flat needs a probability")
        del args[i : i + 2]
        if not 0.0 <= flat <= 1.0:
            sys.exit("triangle-tireworld: --flat %g is not a probability" % flat)
    if len(args) != 1 or not args[0].isdigit() or int(args[0]) < 1:
        sys.exit(__doc__.split("\n\n")[1])
    sys.stdout.write(problem(int(args[0]), flat, reward))


if __name__ == "__main__":
    main(sys.argv[1:])
