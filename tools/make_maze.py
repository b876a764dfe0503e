#!/usr/bin/env python3
"""Write a sample maze level: a deterministic random spanning-tree maze with a few loops.

Usage: tools/make_maze.py [--loops N] WIDTH DEPTH SEED LIGHTS OUT.json [NAME]
Each cell's module type and rotation follow from which neighbours it connects to.
--loops N adds exactly N extra links (loops) to the spanning tree; without it, WIDTH*DEPTH//10
random tries add a few (the sample mazes were made that way).
"""
import json
import random
import sys

SIDES = ["north", "east", "south", "west"]
STEP = {"north": (0, -1), "east": (1, 0), "south": (0, 1), "west": (-1, 0)}
OPEN0 = {"dead_end": ["north"], "corridor": ["north", "south"], "corner": ["north", "east"],
         "tee": ["north", "east", "south"], "cross": SIDES}


def rotated(sides, rotation):
    return {SIDES[(SIDES.index(s) + rotation // 90) % 4] for s in sides}


def module_for(open_sides):
    for module, sides in OPEN0.items():
        for rotation in (0, 90, 180, 270):
            if rotated(sides, rotation) == open_sides:
                return module, rotation
    raise ValueError(open_sides)


def main():
    args = sys.argv[1:]
    loops = None
    if args and args[0] == "--loops":
        loops = int(args[1])
        args = args[2:]
    width, depth, seed, lights = map(int, args[0:4])
    out = args[4]
    name = args[5] if len(args) > 5 else f"Maze {width}x{depth}"
    rng = random.Random(seed)
    links = {(x, z): set() for x in range(width) for z in range(depth)}
    stack, seen = [(0, 0)], {(0, 0)}
    while stack:
        x, z = stack[-1]
        options = [s for s in SIDES if (x + STEP[s][0], z + STEP[s][1]) in links
                   and (x + STEP[s][0], z + STEP[s][1]) not in seen]
        if not options:
            stack.pop()
            continue
        s = rng.choice(options)
        n = (x + STEP[s][0], z + STEP[s][1])
        links[(x, z)].add(s)
        links[n].add(SIDES[(SIDES.index(s) + 2) % 4])
        seen.add(n)
        stack.append(n)
    # A few loops, so light has more than one way around.
    if loops is None:
        for _ in range(max(1, width * depth // 10)):
            x, z = rng.randrange(width), rng.randrange(depth)
            s = rng.choice(SIDES)
            n = (x + STEP[s][0], z + STEP[s][1])
            if n in links:
                links[(x, z)].add(s)
                links[n].add(SIDES[(SIDES.index(s) + 2) % 4])
    else:
        # Exactly `loops` new links (each adds one loop to the tree).
        added = 0
        while added < loops:
            x, z = rng.randrange(width), rng.randrange(depth)
            s = rng.choice(SIDES)
            n = (x + STEP[s][0], z + STEP[s][1])
            if n in links and s not in links[(x, z)]:
                links[(x, z)].add(s)
                links[n].add(SIDES[(SIDES.index(s) + 2) % 4])
                added += 1
    cells = []
    for z in range(depth):
        for x in range(width):
            module, rotation = module_for(links[(x, z)])
            cells.append({"x": x, "z": z, "module": module, "rotation": rotation})
    s = 4.0
    colours = [[30, 24, 16], [14, 20, 32], [28, 12, 10], [12, 26, 14]]
    light_list = []
    for i in range(lights):
        x, z = rng.randrange(width), rng.randrange(depth)
        light_list.append({"type": "point",
                           "position": [x * s + rng.uniform(1, 3), rng.uniform(2, 3),
                                        z * s + rng.uniform(1, 3)],
                           "intensity": colours[i % len(colours)]})
    level = {"format": "mrt-level", "version": 1, "name": name, "cell_size": s,
             "materials": {"floor": [0.6, 0.6, 0.6], "ceiling": [0.7, 0.7, 0.7],
                           "wall": [0.5, 0.5, 0.5]},
             "cells": cells, "lights": light_list, "objects": [], "settings": {}}
    with open(out, "w") as f:
        json.dump(level, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
