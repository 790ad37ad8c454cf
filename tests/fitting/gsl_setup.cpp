// GSL's default error handler aborts; the library assumes main() turned it off. gtest_main
// owns main() here, so do it during static initialisation.
#include <gsl/gsl_errno.h>

namespace {
const bool gsl_handler_off = [] {
  gsl_set_error_handler_off();
  return true;
}();
}  // namespace
