#include "support/AnalyticMaps.hpp"  // the analytic test worlds live in tests/support/
