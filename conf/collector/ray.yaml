# torchrl's Ray-backed collection (pip install -e ".[ray]"); a local Ray instance starts if none runs.
backend: ray
workers: 2
