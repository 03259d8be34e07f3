// Compiled into every executable of a sanitizer build (-DHEDGE_SANITIZE=ON; see the top-level
// CMakeLists.txt): the sanitizer runtimes read these hooks at startup, so the tests, the CLI
// and the fuzzer behave the same however they are started, with no environment to set.

// Fontconfig, which cairo uses to find the fonts of the figures' labels, keeps the patterns
// and caches it builds for the life of the process by design (they are freed only by FcFini,
// which nothing calls at exit); LeakSanitizer reports them as leaks. This suppresses exactly
// the allocations made inside libfontconfig, nothing of hedge's.
extern "C" const char* __lsan_default_suppressions() { return "leak:libfontconfig.so\n"; }

// UndefinedBehaviorSanitizer: print where a report comes from.
extern "C" const char* __ubsan_default_options() { return "print_stacktrace=1"; }
