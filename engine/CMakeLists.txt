# One replica: no threads, no files.
roughgas_module(engine GSL::gsl)
