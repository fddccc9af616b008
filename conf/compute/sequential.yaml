# Everything in this process (debugging, profiling).
backend: sequential
n_jobs: 1
chunk_size: 2048
address: null
query_jobs: 1  # see loky.yaml
memory_check: true  # handover, graph: one clear line, early, when the tables will not fit in memory
