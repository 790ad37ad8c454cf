# Fits, bootstrap, mean-field theory, value(uncertainty) text.
roughgas_module(fitting roughgas_ensemble NLopt::nlopt GSL::gsl Eigen3::Eigen)
