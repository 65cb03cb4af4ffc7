"""The application built on the library: what the `photomoments` command runs.

    scenes       the bundled scenes (photographs, procedural textures, the table of boxes)
    record       Rerun recordings of runs (the extra photomoments[rerun])
    experiments  the paper's experiments as data, their runner and figures
    study        the V-C convergence study: config, runs, pool and Dask, resume, report
    bench        the benchmark of issue 19, under construction: its scenes and their split
    cli          the photomoments command
    output       what they write: SSD, JSON numbers, atomic files

The library (camera, weights, moments, interaction, features, servo, hybrid, sim) imports
nothing from here (docs/design.md, "Layers").
"""
