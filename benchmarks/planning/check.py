#!/usr/bin/python3
"""The planning benchmark's smoke test: a run folder of scripts/planning-benchmark is complete.
- every OMPL log went into the database (ompl_benchmark_statistics parsed it), every planner
  with one run per query;
- results.md has a full row for every map, pipeline and planner of runs.csv;
- the plots are there;
- on the built-in worlds no path of navspace's deterministic planners (the region graph, the
  corridor after it) leaves the true free space.
Usage: check.py RUN_FOLDER. Exit 1 with the reason otherwise."""
import csv
import glob
import os
import sqlite3
import sys

run = sys.argv[1]
problems = []
logs = sorted(glob.glob(run + "/logs/*.log"))
if not logs:
    problems.append("no logs in %s/logs" % run)
db = sqlite3.connect(run + "/benchmark.db")
experiments = db.execute("select id, name from experiments").fetchall()
if len(experiments) != len(logs):
    problems.append("%d logs but %d experiments in the database" % (len(logs), len(experiments)))
queries = {row[0]: None for row in experiments}
for exp_id, name in experiments:
    counts = db.execute("select plannerConfigs.name, count(*) from runs join plannerConfigs on "
                        "runs.plannerid = plannerConfigs.id where experimentid = ? group by "
                        "plannerid", (exp_id,)).fetchall()
    if not counts:
        problems.append("experiment %s has no runs" % name)
    if len(set(c for _, c in counts)) > 1:
        problems.append("experiment %s: planners with different run counts %s" % (name, counts))
rows = list(csv.DictReader(open(run + "/runs.csv")))
table = [l for l in open(run + "/results.md") if l.startswith("| ") and not l.startswith("| map")
         and len(l.strip().strip("|").split("|")) > 5]
cells = {tuple(c.strip() for c in l.strip().strip("|").split("|")[:3]): l for l in table}
for key in {(r["map"], r["pipeline"], r["planner"]) for r in rows}:
    line = cells.get(key)
    if line is None:
        problems.append("results.md has no row for %s" % (key,))
    elif len(line.strip().strip("|").split("|")) != 13:
        problems.append("results.md row for %s is not complete: %s" % (key, line.strip()))
for plot in ("success.svg", "time.svg", "safety.svg"):
    if not os.path.getsize(os.path.join(run, plot)) > 1000:
        problems.append("plot %s is missing or empty" % plot)
for r in rows:
    deterministic = r["planner"] in ("navspace_RegionGraph", "navspace_RegionGraphCorridor")
    if deterministic and r["leaves_true_free"] == "1":
        problems.append("%s on %s, query %s: the path leaves the true free space"
                        % (r["planner"], r["map"], r["query"]))
if problems:
    print("planning benchmark check failed:\n  " + "\n  ".join(problems))
    sys.exit(1)
print("planning benchmark check: %d logs, %d runs, %d table rows, plots present"
      % (len(logs), len(rows), len(table)))
