/* Heap use inside a block of test code, counted in both builds:
 *   - release: malloc and friends are interposed (tests/heap_guard.c) and counted while armed;
 *   - make asan: ASan owns malloc, so the interposer is compiled out and Eigen's own check
 *     (EIGEN_RUNTIME_NO_MALLOC with its assertions, which the release build compiles out with
 *     NDEBUG) aborts on an Eigen allocation instead.
 * heap_guard_end() returns the number of allocations seen since heap_guard_begin(). */
#ifndef WMR_TEST_HEAP_GUARD_H
#define WMR_TEST_HEAP_GUARD_H
#ifdef __cplusplus
extern "C" {
#endif
void wmr_test_heap_arm(int on);
long wmr_test_heap_count(void);
#ifdef __cplusplus
}
#include <Eigen/Core>
inline void heap_guard_begin() {
  Eigen::internal::set_is_malloc_allowed(false);
  wmr_test_heap_arm(1);
}
inline long heap_guard_end() {
  wmr_test_heap_arm(0);
  Eigen::internal::set_is_malloc_allowed(true);
  return wmr_test_heap_count();
}
#endif
#endif
