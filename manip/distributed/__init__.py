"""Chunked batch work, in process or on a Dask cluster (the ``client=`` of the batch functions; :mod:`.runner`)."""
