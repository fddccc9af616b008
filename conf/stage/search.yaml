# The graph search's cost, for the plan tool and the queries stage (search.cost=time).
# regrasps: the paper's, the fewest regrasps + hand-overs (ties: joint travel).
# time: each kind of step weighed by its estimated execution time, regrasp_s for a table
# regrasp (put down and picked up again) and handover_s for a hand-over (ties: joint travel);
# the defaults are fitted to the default dataset's timed plans (docs/decisions.md,
# benchmarks/search_cost.py): execution time ~ 17.5 s + 15.3 s a regrasp + 7.7 s a hand-over.
name: search
cost: regrasps  # regrasps | time
regrasp_s: 15.3
handover_s: 7.7
