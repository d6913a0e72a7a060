"""Studies of many runs: parameter grids and random samples over any config field, run on Dask, results as a
Parquet table, maps of where each variant stands (``lomanip sweep``, ``lomanip sweep-plot``).

- ``runs``: a spec (``lomanip.config.sweep``) expanded into its runs, every config checked up front;
- ``task``: one run as a pure function of its config and seed (what a worker executes);
- ``table``: the Parquet table, written as runs finish, read back for a resume;
- ``engine``: the Dask execution (LocalCluster, a scheduler by address, or the synchronous scheduler);
- ``plots``: the maps and the one-line summaries, from the table alone.
"""
