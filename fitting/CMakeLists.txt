# Distribution fits (NLopt) and the bootstrap.
roughgas_module(fitting roughgas_stats NLopt::nlopt GSL::gsl Eigen3::Eigen)
