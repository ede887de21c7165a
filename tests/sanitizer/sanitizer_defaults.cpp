// Default options of the sanitizer runtimes, linked into every executable of the
// HSC_SANITIZE build, so a binary run by hand behaves as under CTest. ASAN_OPTIONS and
// UBSAN_OPTIONS in the environment still override them.

extern "C" {

const char* __asan_default_options() {
#if defined(HSC_FAST_DDS_WORKAROUND)
  // Fast DDS 2.9 (Debian's binary) deletes RTPSReader objects through a base of the wrong
  // size; only programs that run Fast DDS get this one check turned off.
  return "detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:"
         "new_delete_type_mismatch=0";
#else
  return "detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1";
#endif
}

const char* __ubsan_default_options() {
  return "print_stacktrace=1:halt_on_error=1";
}

// LeakSanitizer suppressions for third-party code only; never for our own leaks.
const char* __lsan_default_suppressions() {
  // Qt 5's offscreen platform plugin (the station's tests) keeps its screen and cursor objects
  // until exit without freeing them.
  return "leak:libqoffscreen.so\n";
}

}  // extern "C"
