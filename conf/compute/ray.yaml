# A ray cluster: compute=ray compute.address=auto (or ray://head:10001); null starts a local one.
# Needs: pip install -e '.[cluster]'
backend: ray
n_jobs: -1
chunk_size: 2048
address: null
query_jobs: 1  # see loky.yaml
memory_check: true  # handover, graph: one clear line, early, when the tables will not fit in memory
