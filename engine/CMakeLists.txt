# One replica: no threads, no files.
roughgas_module(engine Threads::Threads)
