#include "support/AnalyticMaps.hpp"  // the analytic test maps live in tests/support/
