# An existing dask cluster: compute=dask compute.address=tcp://scheduler:8786
# (without an address a local dask cluster is started). Needs: pip install -e '.[cluster]'
backend: dask
n_jobs: -1
chunk_size: 2048
address: null
query_jobs: 1  # see loky.yaml
memory_check: true  # handover, graph: one clear line, early, when the tables will not fit in memory
