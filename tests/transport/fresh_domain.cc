// FreshDomainId (sample_records.h), apart from the sample records because the
// transport benchmarks compile those without the test helpers.
#include "sample_records.h"
#include "testing.h"

namespace budvln::transport::testing {

int FreshDomainId() { return budvln::testing::ReserveDomainId(1, 200); }

}  // namespace budvln::transport::testing
