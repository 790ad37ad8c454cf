# Streaming moments, histograms, blocking analysis, steady-state tests.
roughgas_module(stats roughgas_format Boost::boost)
