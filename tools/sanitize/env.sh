# Sourced by tools/test.sh --sanitize and tools/fuzz.sh: sanitizer run-time options.
#   - any AddressSanitizer or UndefinedBehaviorSanitizer report ends the process with an error, so
#     a test that triggers one fails;
#   - leaks are reported (LeakSanitizer), except Mesa's and LLVM's own (lsan.supp);
#   - the validation layer runs without its synchronization validation (SKIN_SYNC_VALIDATION=0,
#     read by src/gpu/context.cpp): in 1.3.239 that part leaks its state through shared_ptr cycles
#     when a device is destroyed (Vulkan-ValidationLayers issue #5382). Core validation stays on
#     and the tests still fail on any message; the plain suite (tools/test.sh) keeps sync validation.
_skin_sanitize_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1:detect_odr_violation=0:exitcode=23"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=23"
export LSAN_OPTIONS="suppressions=$_skin_sanitize_dir/lsan.supp:print_suppressions=0:exitcode=23"
export SKIN_SYNC_VALIDATION=0
