# Local process pool (joblib loky). n_jobs -1 = all cores.
backend: loky
n_jobs: -1
chunk_size: 2048
address: null
