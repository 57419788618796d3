# skytrain — one Makefile.  `make help` lists the targets.
# ---------------------------------------------------------------- settings
VERSION   := 0.1.0
SOVERSION := 0
CC        ?= cc
PREFIX    ?= /usr/local
DESTDIR   ?=
BINDIR     = $(PREFIX)/bin
LIBDIR     = $(PREFIX)/lib
INCDIR     = $(PREFIX)/include
DATADIR    = $(PREFIX)/share/skytrain
MANDIR     = $(PREFIX)/share/man/man1
PCDIR      = $(LIBDIR)/pkgconfig

DEPS_PC   := fftw3 lapacke openblas plplot cmocka inih libpng zlib muparser
DEB_PKGS  := build-essential pkg-config libfftw3-dev liblapacke-dev libopenblas-dev \
             libplplot-dev plplot-driver-cairo fonts-dejavu-core libcmocka-dev libinih-dev libpng-dev \
             libmuparser-dev libslicot-dev clang libclang-rt-14-dev

CSTD      := -std=c11
# Warnings are fatal in the project's own builds (make test, make sanitize, the
# fuzz targets, CI: they pass WERROR=-Werror), not in a user's `make` with other
# flags or another compiler, where a new warning must not stop the build.
WERROR    ?=
WARN      := -Wall -Wextra $(WERROR)
OPT       ?= -O2
LIB_PC    := fftw3 lapacke openblas plplot inih muparser
PC_CFLAGS  = $(shell pkg-config --cflags $(LIB_PC) 2>/dev/null)
PC_LIBS    = $(shell pkg-config --libs $(LIB_PC) 2>/dev/null)
CMOCKA_CFLAGS = $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   = $(shell pkg-config --libs cmocka 2>/dev/null)
CFLAGS    ?=
ALL_CFLAGS = -DSKYTRAIN_VERSION_STRING=\"$(VERSION)\" -DSKYTRAIN_DATADIR=\"$(DATADIR)\" $(CSTD) $(OPT) $(WARN) -fopenmp -fPIC -MMD -MP -Iinclude $(PC_CFLAGS) $(CFLAGS)
# SLICOT (Lyapunov solver, src/lyapunov.c) has no pkg-config file
LDLIBS_ALL = $(PC_LIBS) -lslicot -fopenmp -lm

B         := build
LIB_SRC   := $(wildcard src/*.c)
CLI_SRC   := $(wildcard src/cli/*.c)
LIB_OBJ   := $(LIB_SRC:src/%.c=$(B)/obj/%.o)
CLI_OBJ   := $(CLI_SRC:src/cli/%.c=$(B)/obj/cli/%.o)
TEST_SRC  := $(wildcard tests/test_*.c)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(B)/tests/%)
BENCH_SRC := $(wildcard bench/*.c)
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(B)/bench/%)

STATIC    := $(B)/lib/libskytrain.a
SONAME    := libskytrain.so.$(SOVERSION)
SHARED    := $(B)/lib/libskytrain.so.$(VERSION)
PROGRAM   := $(B)/bin/skytrain

.PHONY: all build help deps check-deps demo test run-tests bench install uninstall clean sanitize valgrind
# The public targets check the dependencies first, then build in a fresh make
# so that pkg-config sees what `make deps` may just have installed.
all: check-deps
	@$(MAKE) --no-print-directory build
build: $(STATIC) $(SHARED) $(PROGRAM)

help:
	@echo "skytrain $(VERSION) — targets:"
	@echo "  make            build $(STATIC), $(SHARED) and $(PROGRAM)"
	@echo "  make deps       install the Debian packages it needs (apt-get)"
	@echo "  make demo       reproduce the paper: table + figures in build/paper/"
	@echo "  make test       build and run the cmocka test suite"
	@echo "  make bench      run the benchmarks (see docs/performance.md)"
	@echo "  make sanitize   the test suite under AddressSanitizer + UBSan (build-san/)"
	@echo "  make valgrind   the cmocka tests under valgrind memcheck"
	@echo "  make fuzz       each libFuzzer target for FUZZ_SECONDS (60) s (build-fuzz/)"
	@echo "  make soak       the property test with SOAK_COUNT (20000) random cases, SOAK_SEED (1)"
	@echo "  make install    PREFIX=$(PREFIX) DESTDIR=... ; make uninstall"
	@echo "  make clean      remove build/, build-san/ and build-fuzz/"
	@echo "  OPT=-O3 CC=clang CFLAGS=... change the build; WERROR=-Werror makes warnings fatal"
	@echo "                  (make test and make sanitize set it; a plain make does not)"

# ------------------------------------------------------------ dependencies
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
deps:
	$(SUDO) apt-get update -qq
	DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $(DEB_PKGS)

# Run `make deps` first when any pkg-config module is missing.
check-deps:
	@pkg-config --exists $(DEPS_PC) 2>/dev/null || { \
	  echo "skytrain: missing build dependencies ($(DEPS_PC)); running make deps"; \
	  $(MAKE) --no-print-directory deps; }

# ------------------------------------------------------------------ build
$(B)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(B)/obj/cli/%.o: src/cli/%.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(STATIC): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(SHARED): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	$(CC) -shared -Wl,-soname,$(SONAME) $(LDFLAGS_EXTRA) -o $@ $^ $(LDLIBS_ALL)
	ln -sf libskytrain.so.$(VERSION) $(B)/lib/$(SONAME)
	ln -sf $(SONAME) $(B)/lib/libskytrain.so

$(PROGRAM): $(CLI_OBJ) $(STATIC)
	@mkdir -p $(dir $@)
	$(CC) $(OPT) $(LDFLAGS_EXTRA) -o $@ $(CLI_OBJ) $(STATIC) $(LDLIBS_ALL)

# ------------------------------------------------------------------ demo
demo: all
	$(PROGRAM) paper --outdir $(B)/paper

# ------------------------------------------------------------------ tests
$(B)/tests/%: tests/%.c tests/testutil.h $(STATIC)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(CMOCKA_CFLAGS) -Itests $(LDFLAGS_EXTRA) -o $@ $< $(STATIC) $(CMOCKA_LIBS) $(LDLIBS_ALL)

# test_figures reads the figures back: PNG pixels (libpng), PDF streams (zlib)
$(B)/tests/test_figures: CMOCKA_LIBS += $(shell pkg-config --libs libpng zlib 2>/dev/null)

# make test builds with warnings fatal (not through `all`, which is a user's
# build) and then runs the suite.
test: check-deps
	@$(MAKE) --no-print-directory WERROR=-Werror run-tests
run-tests: build $(TEST_BIN)
	@export SKYTRAIN_BIN=$(abspath $(PROGRAM)) SKYTRAIN_TOP=$(abspath .); \
	 pass=0; fail=0; \
	 for t in $(TEST_BIN); do \
	   if $$t; then pass=$$((pass+1)); else fail=$$((fail+1)); echo "FAILED: $$t"; fi; \
	 done; \
	 if [ "$(SKIP_INSTALL_TEST)" != 1 ]; then \
	   if sh tests/install_test.sh $(B)/install-test; then pass=$$((pass+1)); else fail=$$((fail+1)); echo "FAILED: tests/install_test.sh"; fi; \
	 fi; \
	 echo "tests: $$pass passed, $$fail failed"; \
	 [ $$fail -eq 0 ]

# The property test (tests/test_property.c) at length: random command lines
# and profiles; make test runs its default 600 cases.  make soak SOAK_COUNT=N SOAK_SEED=S
SOAK_COUNT ?= 20000
SOAK_SEED  ?= 1
.PHONY: soak
soak: all
	@$(MAKE) --no-print-directory build $(B)/tests/test_property
	SKYTRAIN_BIN=$(abspath $(PROGRAM)) SKYTRAIN_TOP=$(abspath .) PROPERTY_COUNT=$(SOAK_COUNT) \
	  PROPERTY_SEED=$(SOAK_SEED) $(B)/tests/test_property

# ----------------------------------------------------------------- bench
$(B)/bench/%: bench/%.c $(STATIC)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -O3 -march=native -o $@ $< $(STATIC) $(LDLIBS_ALL)

bench: all
	@$(MAKE) --no-print-directory run-bench
run-bench: build $(BENCH_BIN)
	@for b in $(BENCH_BIN); do $$b || exit 1; done

# ------------------------------------------------------------ checkers
# The whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer in
# a separate tree; any report fails the run.  The tree is also built with
# SKY_FAULT_INJECTION, so tests/test_faults.c sweeps the program itself
# (SKY_FAULT_ALLOC=k) as well as the library, with LeakSanitizer watching.
sanitize: check-deps
	@LSAN_OPTIONS=suppressions=$(abspath tests/lsan.supp):print_suppressions=0 \
	 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	 $(MAKE) --no-print-directory B=build-san CFLAGS=-DSKY_FAULT_INJECTION WERROR=-Werror \
	  OPT="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all" \
	  LDFLAGS_EXTRA="-fsanitize=address,undefined" SKIP_INSTALL_TEST=1 run-tests

valgrind: check-deps
	@$(MAKE) --no-print-directory build $(TEST_BIN)
	@export SKYTRAIN_BIN=$(abspath $(PROGRAM)) SKYTRAIN_TOP=$(abspath .) OPENBLAS_NUM_THREADS=1 SKYTRAIN_UNDER_VALGRIND=1; \
	 fail=0; for t in $(TEST_BIN); do \
	   valgrind -q --error-exitcode=3 --leak-check=full --errors-for-leak-kinds=definite --suppressions=$(abspath tests/valgrind.supp) $$t >/dev/null || { fail=1; echo "FAILED under valgrind: $$t"; }; \
	 done; [ $$fail -eq 0 ] && echo "valgrind: no errors, no definite leaks"

# libFuzzer targets of every parser: make fuzz [FUZZ_SECONDS=60], make fuzz-build
include tests/fuzz/fuzz.mk

# --------------------------------------------------------------- install
# The objects that compile DATADIR in (sky_spectrum_datadir, the program's
# search path) are rebuilt when PREFIX changes, so that `make install
# PREFIX=X` after a plain `make` installs a library that names X's spectra.
$(B)/obj/spectrum.o $(B)/obj/cli/random.o: $(B)/datadir.stamp
$(B)/datadir.stamp: FORCE
	@mkdir -p $(B); printf '%s\n' '$(DATADIR)' | cmp -s - $@ || printf '%s\n' '$(DATADIR)' > $@
.PHONY: FORCE
FORCE:

install: all
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR) $(DESTDIR)$(INCDIR)/skytrain \
	           $(DESTDIR)$(PCDIR) $(DESTDIR)$(MANDIR) $(DESTDIR)$(DATADIR)/spectra \
	           $(DESTDIR)$(DATADIR)/models
	install -m 755 $(PROGRAM) $(DESTDIR)$(BINDIR)/skytrain
	install -m 644 $(STATIC) $(DESTDIR)$(LIBDIR)/libskytrain.a
	install -m 755 $(SHARED) $(DESTDIR)$(LIBDIR)/libskytrain.so.$(VERSION)
	ln -sf libskytrain.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME)
	ln -sf $(SONAME) $(DESTDIR)$(LIBDIR)/libskytrain.so
	install -m 644 include/skytrain.h $(DESTDIR)$(INCDIR)/skytrain.h
	install -m 644 include/skytrain/*.h $(DESTDIR)$(INCDIR)/skytrain/
	install -m 644 docs/skytrain.1 $(DESTDIR)$(MANDIR)/skytrain.1
	cp -R spectra/. $(DESTDIR)$(DATADIR)/spectra/
	cp -R models/. $(DESTDIR)$(DATADIR)/models/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(LIBDIR)|' -e 's|@INCDIR@|$(INCDIR)|' \
	    -e 's|@VERSION@|$(VERSION)|' -e 's|@REQUIRES@|$(LIB_PC)|' src/skytrain.pc.in \
	    > $(DESTDIR)$(PCDIR)/skytrain.pc

uninstall:
	rm -f $(DESTDIR)$(BINDIR)/skytrain $(DESTDIR)$(LIBDIR)/libskytrain.a \
	      $(DESTDIR)$(LIBDIR)/libskytrain.so.$(VERSION) $(DESTDIR)$(LIBDIR)/$(SONAME) \
	      $(DESTDIR)$(LIBDIR)/libskytrain.so $(DESTDIR)$(INCDIR)/skytrain.h \
	      $(DESTDIR)$(PCDIR)/skytrain.pc $(DESTDIR)$(MANDIR)/skytrain.1
	rm -rf $(DESTDIR)$(INCDIR)/skytrain $(DESTDIR)$(DATADIR)

clean:
	rm -rf $(B) build-san build-fuzz

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d)
