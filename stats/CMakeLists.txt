# Streaming moments, histograms, blocking analysis, steady-state tests.
roughgas_module(stats Boost::boost)
