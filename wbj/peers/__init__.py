"""Peer IK libraries (pink, PlaCo) on wbj's task, for the benchmark (:mod:`wbj.bench`)."""
