# skytrain — libFuzzer targets (tests/fuzz/README.md).  Included by the main
# Makefile; uses its CSTD, WARN, PC_CFLAGS, PC_LIBS, LIB_SRC, VERSION, DATADIR.
#
#   make fuzz-build                  build the targets into build-fuzz/bin/
#   make fuzz [FUZZ_SECONDS=60]      build, then run each target that long on a
#                                    scratch corpus (build-fuzz/corpus/NAME,
#                                    seeded from tests/fuzz/corpus/NAME and
#                                    tests/fuzz/regress/NAME but its open-*
#                                    files, unfixed bugs); any crash, leak
#                                    or timeout fails the make; reproducers go
#                                    to build-fuzz/artifacts/
#   make fuzz FUZZ_TARGETS="spec parse"   only some targets
FUZZ_CC      ?= clang
FUZZ_B       := build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_NAMES   := $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ_TARGETS ?= $(FUZZ_NAMES)
FUZZ_FLAGS   ?= -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
FUZZ_SAN      = -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS   = -DSKYTRAIN_VERSION_STRING=\"$(VERSION)\" -DSKYTRAIN_DATADIR=\"$(DATADIR)\" \
                $(CSTD) -g -O1 $(WARN) -fopenmp -MMD -MP -Iinclude $(PC_CFLAGS) $(FUZZ_CMPLX)
# glibc's <complex.h> defines C11's CMPLX for GCC only; clang has the builtin.
FUZZ_CMPLX    = '-DCMPLX(x,y)=__builtin_complex((double)(x),(double)(y))'
FUZZ_LIB_OBJ := $(LIB_SRC:src/%.c=$(FUZZ_B)/obj/%.o)
FUZZ_BIN     := $(FUZZ_NAMES:%=$(FUZZ_B)/bin/fuzz_%)

.PHONY: fuzz fuzz-build
# the objects stay (make would drop them as intermediates of the pattern rules)
.SECONDARY: $(FUZZ_LIB_OBJ) $(FUZZ_NAMES:%=$(FUZZ_B)/obj/fuzz/fuzz_%.o)
fuzz-build: $(FUZZ_BIN)

$(FUZZ_B)/obj/%.o: src/%.c
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link $(FUZZ_SAN) -c $< -o $@

$(FUZZ_B)/obj/fuzz/%.o: tests/fuzz/%.c tests/fuzz/fuzz_common.h
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link $(FUZZ_SAN) -c $< -o $@

$(FUZZ_B)/bin/fuzz_%: $(FUZZ_B)/obj/fuzz/fuzz_%.o $(FUZZ_LIB_OBJ)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) -fsanitize=fuzzer $(FUZZ_SAN) -o $@ $< $(FUZZ_LIB_OBJ) $(LDLIBS_ALL)

# Every target runs (one at a time) even when an earlier one fails; the make
# fails at the end if any did.  The scratch corpus grows in build-fuzz/ only.
fuzz: fuzz-build
	@mkdir -p $(FUZZ_B)/artifacts
	@fail=""; for t in $(FUZZ_TARGETS); do \
	   c=$(FUZZ_B)/corpus/$$t; mkdir -p $$c; \
	   for d in tests/fuzz/corpus/$$t tests/fuzz/regress/$$t; do \
	     [ -d $$d ] && find $$d -maxdepth 1 -type f ! -name 'open-*' -exec cp -p {} $$c/ \; ; \
	   done; \
	   echo "fuzz: $$t for $(FUZZ_SECONDS) s on $$c"; \
	   OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 \
	   $(FUZZ_B)/bin/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) $(FUZZ_FLAGS) \
	     -artifact_prefix=$(FUZZ_B)/artifacts/$$t- $$c \
	     > $(FUZZ_B)/fuzz_$$t.log 2>&1 || { fail="$$fail $$t"; echo "fuzz: $$t FAILED, see $(FUZZ_B)/fuzz_$$t.log"; }; \
	   grep -E '^(#[0-9]+[[:space:]]+DONE|stat::number_of_executed_units|stat::average_exec_per_sec)' $(FUZZ_B)/fuzz_$$t.log; \
	   grep -E '^(==[0-9]+==ERROR|SUMMARY|artifact_prefix|Test unit written)' $(FUZZ_B)/fuzz_$$t.log; \
	 done; \
	 if [ -n "$$fail" ]; then echo "fuzz: failed:$$fail"; exit 1; fi; \
	 echo "fuzz: $(words $(FUZZ_TARGETS)) target(s), no crash, leak or timeout"

# The corpus regression test also runs the target sources (it #includes them).
$(B)/tests/test_fuzz_corpus: $(wildcard tests/fuzz/*.c tests/fuzz/*.h)

-include $(FUZZ_LIB_OBJ:.o=.d) $(FUZZ_BIN:$(FUZZ_B)/bin/%=$(FUZZ_B)/obj/fuzz/%.d)
