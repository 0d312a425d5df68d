// The closed form allocates nothing on its success path (it seeds every solve and the guided
// calibration calls it often): counted through a replacement of the global operator new.
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "fieldtrack/calib/closed_form.hpp"
#include "fieldtrack/calib/observation_model.hpp"
#include "synthetic.hpp"

namespace {
thread_local long g_allocations = 0;
}  // namespace

// Every plain form is replaced, so memory never crosses between this pair and the default (or a
// sanitizer's) pair.
namespace {
void* counted_allocation(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) {
  return counted_allocation(size);
}
void* operator new[](std::size_t size) {
  return counted_allocation(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return std::malloc(size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace fieldtrack::calib {
namespace {

TEST(Allocation, ClosedFormAndObservationModelAllocateNothingOnSuccess) {
  const transforms::StationPose station = synthetic::runway_station();
  const Eigen::Vector3d b(0.0, -50.0, 0.0), c(0.0, 50.0, 0.3);
  const PointSighting first{b, transforms::observe(station, b)}, second{c, transforms::observe(station, c)};
  const long before = g_allocations;
  const Result<transforms::StationPose> got = closed_form(first, second);
  const PredictedAngles predicted = predict_angles(got.value(), Model::tilt, b);
  const long after = g_allocations;
  EXPECT_TRUE(got.ok());
  EXPECT_TRUE(predicted.valid);
  EXPECT_EQ(after - before, 0);
  // The counter works: a failure builds its reason string.
  const long before_failure = g_allocations;
  EXPECT_FALSE(closed_form(first, first).ok());
  EXPECT_GT(g_allocations - before_failure, 0);
}

}  // namespace
}  // namespace fieldtrack::calib
