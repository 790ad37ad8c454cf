# One replica: no threads, no files.
roughgas_module(engine roughgas_serial GSL::gsl)
