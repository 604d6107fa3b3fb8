#!/usr/bin/python3
"""Plots of a navspace_planning_benchmark run (its runs.csv): success, planning time and the share
of solved paths that leave the true free space or collide with the true world, per map,
pipeline and planner. Writes OUT/success.svg, OUT/time.svg, OUT/safety.svg.
Usage: plot.py RUN_FOLDER [OUT]  (Debian's python3-matplotlib; no other package)."""
import csv
import statistics
import sys
from collections import OrderedDict, defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

run = sys.argv[1]
out = sys.argv[2] if len(sys.argv) > 2 else run
rows = list(csv.DictReader(open(run + "/runs.csv")))
maps = list(OrderedDict.fromkeys(r["map"] for r in rows))
planners = list(OrderedDict.fromkeys(r["planner"] for r in rows))
by = defaultdict(list)
for r in rows:
    by[(r["map"], r["planner"])].append(r)

colours = {"navspace": "#1b7837", "navspace_corridor": "#5aae61", "octomap_unknown_free": "#c51b7d",
           "octomap_unknown_occupied": "#8e0152"}
pipeline_of = {r["planner"]: r["pipeline"] for r in rows}


def draw(ax, value, ylabel, title, names, log=False):
    width = 0.8 / len(planners)
    for k, p in enumerate(planners):
        ys = [value(by[(m, p)]) for m in names]
        xs = [i + (k - len(planners) / 2 + 0.5) * width for i in range(len(names))]
        shade = colours.get(pipeline_of[p], "#777777")
        hatch = {"RRTConnect": "", "RRTstar": "//", "PRM": "..", "RegionGraph": "",
                 "RegionGraphCorridor": "xx"}.get(p.split("_")[-1], "")
        ax.bar(xs, [y if y == y else 0 for y in ys], width, color=shade, hatch=hatch,
               edgecolor="white", label=p)
        for x, y in zip(xs, ys):
            if y == 0:  # a measured zero, not a missing bar
                ax.text(x, 0, "0", ha="center", va="bottom", fontsize=6, color=shade)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    if log:
        ax.set_yscale("log")


def bars(value, ylabel, title, path, log=False):
    fig, ax = plt.subplots(figsize=(max(8, 1.6 * len(maps) * len(planners) / 6), 4.2))
    draw(ax, value, ylabel, title, maps, log)
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def success(rs):
    return 100.0 * sum(r["solved"] == "1" for r in rs) / len(rs) if rs else float("nan")


def median_time_ms(rs):
    t = [1e3 * float(r["time_s"]) for r in rs if r["solved"] == "1"]
    return statistics.median(t) if t else float("nan")


def checked(rs):
    return [r for r in rs if r["solved"] == "1" and r["leaves_true_free"] != ""]


def leaving(rs):
    c = checked(rs)
    return 100.0 * sum(r["leaves_true_free"] == "1" for r in c) / len(c) if c else float("nan")


def depth(rs):
    # How far the robot sphere reaches into the true walls, floor or ceiling (0: it keeps clear),
    # the median over solved paths.
    c = [max(0.0, -float(r["min_true_clearance"])) for r in checked(rs)]
    return statistics.median(c) if c else float("nan")


bars(success, "solved queries, %", "Success per map and planner", out + "/success.svg")
bars(median_time_ms, "median planning time of solved runs, ms (log)", "Planning time",
     out + "/time.svg", log=True)
truth_maps = [m for m in maps if any(checked(by[(m, p)]) for p in planners)]
if truth_maps:
    fig, axes = plt.subplots(1, 2, figsize=(max(12, 2.2 * len(truth_maps) * len(planners) / 6), 4.4))
    draw(axes[0], leaving, "solved paths leaving the true free space, %",
         "Through a true wall, block or floor (path centre outside the true free space)", truth_maps)
    draw(axes[1], depth, "median depth into the true world, map units",
         "How far the robot sphere reaches past the true walls", truth_maps, log=False)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    fig.legend(handles, labels, fontsize=7, ncol=4, loc="lower center")
    fig.savefig(out + "/safety.svg")
    plt.close(fig)
print("plots: %s/success.svg, time.svg, safety.svg" % out)
