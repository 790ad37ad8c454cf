# value(uncertainty) text by the PDG rounding rule.
roughgas_module(format)
