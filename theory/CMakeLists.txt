# Mean-field theory: coefficients, closed-form steady and cooling states, the ODE pair.
roughgas_module(theory GSL::gsl)
