#!/usr/bin/env python3
"""Random legal Treasure-like worlds with a solvability check, to hunt for where learning breaks.

usage: tools/random-world.py SEED [--vary] [--big] > world.tw   (exit 3: no solvable world)

--big: larger worlds (18-28 columns, 4-6 floors, 3-7 doors), another layout for the seed.

--vary: the same layout (the same SEED without it gives the same map, objects and couplings)
with its physics and task varied from a second stream of the seed: the cell size (32, 40, 48
or 64 px), each lever's flip probability (0.5, 0.8 or 1), a lever goal written on the angle
the learner observes (`lever0.angle > 0.5`), and a start spread over the stretch of the top
floor around the home ladder.

A hunt: for s in $(seq 300 335); do tools/random-world.py $s > /tmp/hunt/g$s.tw; done, then
`tsc check` each and `tsc sweep /tmp/hunt/*.tw --seeds 0-2 --rollouts 20 --jobs 2`.
The solvability check is a search over cells, door states and the bag (walking is blocked by
a closed door and by a ladder that runs through a floor, a hole drops one floor); it does not
know where options end, so a "place" goal is put where options do end (a floor's ends, the
foot or top of a ladder), and a world can still be one that no option sequence solves.
Floors at rows 1, 3, 5, ...; between two floors a wall row with ladders and sometimes a hole
(a one-way drop). Doors on floor cells opened by levers (two-way, linked pairs, one-way) or by
a key and bolt. Goals: a pickup brought home, a false boolean, a lever's state, a position.
"""
import random
import sys
from collections import deque

seed = int(sys.argv[1])
flags = sys.argv[2:]
if any(f not in ("--vary", "--big") for f in flags):
    sys.exit("usage: tools/random-world.py SEED [--vary] [--big]")
vary = "--vary" in flags
big = "--big" in flags
r = random.Random(seed)


def attempt():
    cols = r.randint(18, 28) if big else r.randint(8, 18)
    floors = r.randint(4, 6) if big else r.randint(2, 5)
    rows = 2 * floors + 1
    grid = [["/"] * cols for _ in range(rows)]
    floor_rows = [1 + 2 * k for k in range(floors)]
    for f in floor_rows:
        for c in range(1, cols - 1):
            grid[f][c] = " "
    home = r.randint(1, cols - 2)
    grid[0][home] = "L"
    for k in range(floors - 1):
        wr = floor_rows[k] + 1
        for c in r.sample(range(1, cols - 1), r.choice([1, 1, 2])):
            grid[wr][c] = "L"
        if r.random() < 0.35:
            c = r.randint(2, cols - 3)
            if all(grid[wr][x] == "/" for x in (c - 1, c, c + 1)) and grid[wr - 2][c] != "L" if wr >= 2 else True:
                grid[wr][c] = " "

    def special(f, c):
        above = grid[f - 1][c]
        below = grid[f + 1][c] if f + 1 < rows else "/"
        return above != "/" or below != "/"

    free = [(c, f) for f in floor_rows for c in range(1, cols - 1) if not special(f, c)]
    r.shuffle(free)
    used = set()

    def take():
        while free:
            c, f = free.pop()
            if any((c + d, f) in used for d in (-1, 0, 1)):
                continue
            used.add((c, f))
            return c, f
        return None

    objs = {}  # name -> (kind, col, row, extra)
    couples = []  # (src, src_value_trigger or None for two-way, [(target, value or negate)])
    tw_couples = []
    gold = take()
    if gold is None:
        return None
    objs["gold"] = ("treasure", gold[0], gold[1], {})
    ndoors = r.randint(3, 7) if big else r.randint(0, 5)
    levers = []
    bolts = []
    oneway_doors = []
    for d in range(ndoors):
        door = take()
        spot = take()
        if door is None or spot is None:
            break
        how = r.choice(["lever", "lever", "oneway", "bolt", "linked"])
        closed = True if how == "bolt" else r.random() < 0.7
        objs[f"door{d}"] = ("door", door[0], door[1], {"closed": closed})
        if how == "bolt":
            key = take()
            if key is None:
                break
            objs[f"key{d}"] = ("key", key[0], key[1], {})
            objs[f"bolt{d}"] = ("bolt", spot[0], spot[1], {"key": f"key{d}"})
            tw_couples.append(f"couple bolt{d}.locked -> door{d}.closed")
            couples.append(("two", f"bolt{d}.locked", [(f"door{d}.closed", False)]))
            bolts.append(f"bolt{d}")
        else:
            up = r.random() < 0.5
            flip = r.choice([0.8, 0.8, 1])
            objs[f"lever{d}"] = ("lever", spot[0], spot[1], {"up": up, "flip": flip})
            levers.append(f"lever{d}")
            neg = up != closed
            if how in ("lever", "linked"):
                tw_couples.append(f"couple lever{d}.up -> {'!' if neg else ''}door{d}.closed")
                couples.append(("two", f"lever{d}.up", [(f"door{d}.closed", neg)]))
            else:
                src = "!" if up else ""
                tw_couples.append(f"couple {src}lever{d}.up => !door{d}.closed")
                couples.append(("one", f"lever{d}.up", (not up), [(f"door{d}.closed", False)]))
                oneway_doors.append(f"door{d}")
    # Linked pair: the last two levers flip each other (as the stock game's handles).
    if len(levers) >= 2 and r.random() < 0.5:
        a, b = levers[-2], levers[-1]
        ua, ub = objs[a][3]["up"], objs[b][3]["up"]
        neg = ua != ub
        tw_couples.append(f"couple {a}.up -> {'!' if neg else ''}{b}.up")
        couples.append(("two", f"{a}.up", [(f"{b}.up", neg)]))
        tw_couples.append(f"couple {b}.up -> {'!' if neg else ''}{a}.up")
        couples.append(("two", f"{b}.up", [(f"{a}.up", neg)]))

    goal_kind = r.choice(["pickup", "pickup", "pickup", "bool", "lever", "place"])
    if goal_kind == "bool" and not bolts:
        goal_kind = "pickup"
    if goal_kind == "lever" and not levers:
        goal_kind = "pickup"

    # ---- solvability: BFS over (col, floor, vars, items) ----
    bools0 = {}
    for n, (k, c, f, ex) in objs.items():
        if k == "door":
            bools0[f"{n}.closed"] = ex["closed"]
        if k == "lever":
            bools0[f"{n}.up"] = ex["up"]
        if k == "bolt":
            bools0[f"{n}.locked"] = True
    names = sorted(bools0)

    def apply(bools, var, val):
        # Set var, run couplings, each variable at most once.
        done = set()
        queue = [(var, val)]
        while queue:
            v, x = queue.pop(0)
            if v in done or bools[v] == x:
                continue
            done.add(v)
            bools[v] = x
            for cpl in couples:
                if cpl[0] == "two" and cpl[1] == v:
                    for t, neg in cpl[2]:
                        queue.append((t, (not x) if neg else x))
                if cpl[0] == "one" and cpl[1] == v and x == cpl[2]:
                    for t, val2 in cpl[3]:
                        queue.append((t, val2))

    at_cell = {(c, f): n for n, (k, c, f, ex) in objs.items() if k != "door"}
    doors = {(c, f): n for n, (k, c, f, ex) in objs.items() if k == "door"}
    start = (home, 1, tuple(bools0[n] for n in names), frozenset())
    target_goal = None
    if goal_kind == "pickup":
        goal_expr = "has(gold) && agent.row == 0"
    elif goal_kind == "bool":
        b = r.choice(bolts)
        goal_expr = f"!{b}.locked && agent.row == 0"
    elif goal_kind == "lever":
        lv = r.choice(levers)
        want = not objs[lv][3]["up"]
        goal_expr = f"{'' if want else '!'}{lv}.up"
    else:
        # Where options end: a floor's two ends, and the feet and tops of ladders.
        cands = [(c, f) for f in floor_rows for c in range(1, cols - 1)
                 if (c, f) not in doors and f > 1 and (c in (1, cols - 2) or grid[f - 1][c] == "L" or grid[f + 1][c] == "L")]
        if not cands:
            return None
        target_goal = r.choice(cands)
        goal_expr = f"agent.col == {target_goal[0]} && agent.row == {target_goal[1]}"

    def is_goal(col, f, bools, items, home_reached):
        bd = dict(zip(names, bools))
        if goal_kind == "pickup":
            return home_reached and "gold" in items
        if goal_kind == "bool":
            return home_reached and not bd[f"{b}.locked"]
        if goal_kind == "lever":
            return bd[f"{lv}.up"] == want
        return (col, f) == target_goal

    seen = {start}
    q = deque([start])
    solvable = False
    while q:
        col, f, bools, items = q.popleft()
        if is_goal(col, f, bools, items, False):
            solvable = True
            break
        if f == 1 and col == home and is_goal(col, f, bools, items, True):
            solvable = True
            break
        bd = dict(zip(names, bools))
        nexts = []
        through = grid[f - 1][col] == "L" and f + 1 < rows and grid[f + 1][col] == "L"
        for dc in (() if through else (-1, 1)):
            c2 = col + dc
            if grid[f][c2] == "/":
                continue
            dn = doors.get((c2, f))
            if dn and bd[f"{dn}.closed"]:
                continue
            if f + 1 < rows and grid[f + 1][c2] == " ":
                # A hole: walking onto it drops to the floor below (one way).
                nexts.append((c2, f + 2, bools, items))
            else:
                nexts.append((c2, f, bools, items))
        if f + 1 < rows and grid[f + 1][col] == "L":
            nexts.append((col, f + 2, bools, items))
        if f - 1 >= 1 and grid[f - 1][col] == "L" and f - 2 >= 1:
            nexts.append((col, f - 2, bools, items))
        n = at_cell.get((col, f))
        if n:
            k = objs[n][0]
            b2 = dict(bd)
            it = set(items)
            if k == "lever":
                apply(b2, f"{n}.up", not b2[f"{n}.up"])
            elif k in ("key", "treasure") and n not in items:
                it.add(n)
            elif k == "bolt" and b2[f"{n}.locked"] and objs[n][3]["key"] in items and ("used:" + objs[n][3]["key"]) not in items:
                it.add("used:" + objs[n][3]["key"])
                apply(b2, f"{n}.locked", False)
            nexts.append((col, f, tuple(b2[x] for x in names), frozenset(it)))
        for s in nexts:
            if s not in seen:
                seen.add(s)
                q.append(s)
    if not solvable:
        return None

    # --vary: a second stream, drawn only here, so that the layout is the one without it.
    v = random.Random(seed * 7919 + 17)
    cell = v.choice([32, 40, 48, 64]) if vary else 48
    if vary:
        for n, (k, c, f, ex) in objs.items():
            if k == "lever":
                ex["flip"] = v.choice([0.5, 0.8, 1])
        if goal_kind == "lever" and v.random() < 0.5:
            goal_expr = f"{lv}.angle {'>' if want else '<'} 0.5"
    start_x = "%d * cell + cell / 2 + round(normal(0, 2))" % home
    start_y = "floor(abs(normal(0, 1.33)))"
    if vary and v.random() < 0.5:
        # The stretch of the top floor the agent reaches from the home ladder's foot without
        # a door or a hole: a start anywhere on it, standing.
        lo = hi = home
        blocked = lambda c: (c, 1) in doors or grid[1][c] == "/" or grid[2][c] == " "
        while not blocked(lo - 1):
            lo -= 1
        while not blocked(hi + 1):
            hi += 1
        if hi > lo:
            start_x = "round(uniform(%d * cell + cell / 2, %d * cell + cell / 2))" % (lo, hi)
            start_y = "cell"
    out = []
    varied = f", cell {cell}, varied" if vary else ""
    out.append(f"// Random world {seed} (tools/random-world.py{' --vary' if vary else ''}{' --big' if big else ''}): {cols} columns, {floors} floors, {ndoors} doors, goal {goal_kind}{varied}.")
    out.append("use platform\nuse objects\n")
    out.append("map {\n    cell %d\n    legend" % cell + " {\n        '/' = wall\n        'L' = ladder\n        ' ' = open\n    }\n    rows {")
    for row in grid:
        out.append('        "' + "".join(row) + '"')
    out.append("    }\n}\n")
    observe = ["    x = agent.x / width", "    y = agent.y / height"]
    for n, (k, c, f, ex) in objs.items():
        fields = []
        if k == "door":
            fields.append(f"closed = {'true' if ex['closed'] else 'false'}")
            if n in oneway_doors:
                observe.append(f"    {n}_closed = {n}.closed")
        if k == "lever":
            fields.append(f"up = {'true' if ex['up'] else 'false'}")
            if ex["flip"] != 0.8:
                fields.append(f"flip = {ex['flip']}")
            observe.append(f"    {n}_angle = {n}.angle")
        if k == "bolt":
            fields.append(f"key = {ex['key']}")
            observe.append(f"    {n}_locked = {n}.locked")
        if k in ("key", "treasure"):
            observe.append(f"    {n}_x = {n}.x / width")
            observe.append(f"    {n}_y = {n}.y / height")
        extra = (" { " + ", ".join(fields) + " }") if fields else ""
        out.append(f"place {n}: {k} at ({c}, {f}){extra}")
    out.append("")
    out.extend(tw_couples)
    out.append("")
    out.append("start {\n    agent.x = %s\n    agent.y = %s\n}\n" % (start_x, start_y))
    out.append(f"goal {goal_expr}\n")
    out.append("observe {")
    out.extend(observe)
    out.append("}")
    return "\n".join(out)


for _ in range(200):
    w = attempt()
    if w:
        print(w)
        sys.exit(0)
sys.exit(3)
