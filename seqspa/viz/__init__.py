"""Viewers of recorded episodes: the 3D replay (:mod:`seqspa.viz.rerun_replay`, extra ``viz``)."""
