"""
The analysis of a run: metrics, the thesis's chapter-6 figures, bags and runner output.

* :mod:`auv_analysis.metrics` -- :class:`~auv_analysis.metrics.Histories` and the metrics;
* :mod:`auv_analysis.plots` -- the figures;
* :mod:`auv_analysis.histories` -- histories from recorded CDR messages (the graph's codecs,
  through :mod:`auv_analysis._codecs`);
* :mod:`auv_analysis.run_info` -- L, W, slots and dt of a run (``run.json``);
* :mod:`auv_analysis.inputs` -- runner folders and bags;
* :mod:`auv_analysis.analyze` -- the ``analyze`` command (``auv analyze``).
"""
