"""Launch-dispersion studies: many socket-free launches under uncertainty, run on Dask.

* :mod:`.spec`: the study file, its quantities and the per-run seeds;
* :mod:`.runs`: one launch, and a batch of them (what a Dask task runs);
* :mod:`.store`: the results directory, written as batches finish, resumable;
* :mod:`.summary`: the statistics of ``summary.json``;
* :mod:`.early_stop`: which batches a point runs when a study stops it once its answer is clear;
* :mod:`.dask_runner`: the study on a Dask cluster, local or remote;
* :mod:`.tool_setup`: what the study tools share (their options, opening a study).
"""
