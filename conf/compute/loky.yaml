# Local process pool (joblib loky). n_jobs -1 = all cores.
backend: loky
n_jobs: -1
chunk_size: 2048
address: null
# queries: the four conditions in this many processes. The tables are the same for any value
# (tests/stages/test_queries.py); 2 on 2 cores is 1.5x faster than 1 (nextage x ttube: 82 -> 54 s
# wall, 142 -> 94 s CPU; 4: 68 s). Each process loads the pair's search graphs (~14 GB for the
# drill pairs at paper scale): fewer run, with a warning, where they would not fit in memory.
query_jobs: 2
# Online planning (queries, plan) runs n_jobs // query_jobs IK and collision threads.
memory_check: true  # handover, graph: one clear line, early, when the tables will not fit in memory
