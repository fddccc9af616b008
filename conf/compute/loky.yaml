# Local process pool (joblib loky). n_jobs -1 = all cores.
backend: loky
n_jobs: -1
chunk_size: 2048
address: null
query_jobs: 1  # queries: conditions in this many processes (1: one after another, so
# that the per-task timings are not disturbed; 2-4 on a paper-scale run, ~5 GB each).
# Online planning (queries, plan) runs n_jobs // query_jobs IK and collision threads.
memory_check: true  # handover, graph: one clear line, early, when the tables will not fit in memory
