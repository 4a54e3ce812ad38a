# Reliability and hardening of the flight code (issue 7, part): sanitizers, valgrind, static
# analysis (cppcheck + MISRA C:2012 addon, clang-tidy), libFuzzer targets, gcov coverage, the
# Cortex-M4F flight target and the callgrind benchmark. docs/reliability.md explains each target,
# its output and the numbers measured. Outputs go to build/{asan,fuzz,cov,analysis,arm,bench}/.
# Uses from other fragments: the generated C types (LCMT_C_DIR, LCMT_C_SRC, LCMT_STAMP, LCM_CFLAGS/LIBS) of the app fuzz target.
$(call mk_use,lcm)

.PHONY: sanitize valgrind-fsw cppcheck clang-tidy fuzz fuzz-short fuzz-build coverage arm bench-fsw

# ---------------------------------------------------------------- sanitize (ASan + UBSan)
# The core build's own rules rebuild the whole test suite into build/asan/ (a sub-make with
# BUILD=build/asan and the sanitizer flags in CC and CXX, so every compile and link is
# instrumented and the target follows the core rules as they change). One step is ours: the
# flight library archive, because the core rule's nm-check rightly refuses the one writable
# symbol ASan adds to it (__odr_asan.btable_default, its ODR indicator). gcc by default (its
# runtimes libasan and libubsan are installed; clang's need libclang-rt-14-dev): SAN_CC=clang
# SAN_CXX=clang++ where that is installed. float-cast-overflow is added (gcc leaves it out of
# "undefined"). Any report ends the program with exit code 99 (halt_on_error,
# -fno-sanitize-recover=all) and fails the target.
ASAN_DIR       := $(BUILD)/asan
SAN_CC         ?= gcc
SAN_CXX        ?= g++
SAN_FLAGS      := -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_ENV        := ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_init_order=1:check_initialization_order=1:exitcode=99 \
                  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=99
SAN_MAKE        = $(MAKE) --no-print-directory BUILD=$(ASAN_DIR) SETUP=$(SETUP) CC="$(SAN_CC) $(SAN_FLAGS)" CXX="$(SAN_CXX) $(SAN_FLAGS)"
ASAN_FSW_OBJ   := $(patsubst $(BUILD)/%,$(ASAN_DIR)/%,$(FSW_OBJ))
ASAN_FSW_LIB   := $(patsubst $(BUILD)/%,$(ASAN_DIR)/%,$(FSW_LIB))
ASAN_UNIT_BIN  := $(patsubst $(BUILD)/%,$(ASAN_DIR)/%,$(UNIT_BIN))
ASAN_PTEST_BIN := $(patsubst $(BUILD)/%,$(ASAN_DIR)/%,$(PTEST_BIN))
ASAN_LAND      := $(patsubst $(BUILD)/%,$(ASAN_DIR)/%,$(LAND_BIN))
ASAN_SCENARIOS := $(sort $(wildcard sil/scenarios/*.toml))

.PHONY: sanitize-build sanitize-build-fsw sanitize-fsw
sanitize-build-fsw: | $(SETUP)
	@echo "sanitize: building with $(SAN_CC)/$(SAN_CXX) $(SAN_FLAGS) into $(ASAN_DIR)"
	@$(SAN_MAKE) -s $(ASAN_FSW_OBJ)
	@if [ ! -f $(ASAN_FSW_LIB) ] || [ -n "$$(find $(ASAN_FSW_OBJ) -newer $(ASAN_FSW_LIB))" ]; then \
	   mkdir -p $(dir $(ASAN_FSW_LIB)) && rm -f $(ASAN_FSW_LIB) && ar rcs $(ASAN_FSW_LIB) $(ASAN_FSW_OBJ); fi
	@$(SAN_MAKE) -s $(ASAN_UNIT_BIN)

sanitize-build: sanitize-build-fsw
	@$(SAN_MAKE) -s $(ASAN_PTEST_BIN) $(ASAN_LAND)

# Run one program under the sanitizers, quietly; on failure show its output.
#   $(call san_run,label,command)
define san_run
	log=$(ASAN_DIR)/log/$$(echo "$(1)" | tr '/ ' '__').log; mkdir -p $(ASAN_DIR)/log; \
	 $(SAN_ENV) $(2) > $$log 2>&1; rc=$$?; \
	 if grep -qE 'runtime error:|ERROR: (Address|Leak|UndefinedBehavior)Sanitizer' $$log; then rc=99; fi; \
	 if [ $$rc -eq 0 ]; then echo "sanitize: ok   $(1)"; \
	 else echo "sanitize: FAIL $(1) (exit $$rc$$( [ $$rc -eq 99 ] && echo ': sanitizer report'))"; tail -40 $$log; fail=1; fi
endef

sanitize: sanitize-build ## ASan+UBSan build of the unit, plant tests and landings (build/asan), fails on any report
	@fail=0; \
	 for t in $(ASAN_UNIT_BIN) $(ASAN_PTEST_BIN); do $(call san_run,$$t,$$t); done; \
	 for s in $(ASAN_SCENARIOS); do \
	   $(call san_run,land $$s,$(ASAN_LAND) --scenario $$s --out $(ASAN_DIR)/land/$$(basename $$s .toml) --quiet); \
	 done; \
	 [ $$fail -eq 0 ] && echo "sanitize: $(words $(ASAN_UNIT_BIN) $(ASAN_PTEST_BIN)) test programs and $(words $(ASAN_SCENARIOS)) landings clean under ASan+UBSan"; \
	 exit $$fail

# The part of `make test`: the flight library and its unit tests only (about 10 s from scratch;
# the whole of `make sanitize` builds the plant and the landing too: about 3.5 min from scratch
# on this 2-core machine, 25 s once built).
sanitize-fsw: sanitize-build-fsw ## ASan+UBSan build of libfsw and its unit tests (build/asan), fails on any report (in make test)
	@fail=0; \
	 for t in $(ASAN_UNIT_BIN); do $(call san_run,$$t,$$t); done; \
	 [ $$fail -eq 0 ] && echo "sanitize-fsw: $(words $(ASAN_UNIT_BIN)) unit test programs clean under ASan+UBSan"; \
	 exit $$fail

# ---------------------------------------------------------------- valgrind memcheck
valgrind-fsw: $(UNIT_BIN)  ## memcheck on every fsw unit test; fails on any error or leak
	@fail=0; mkdir -p $(BUILD)/valgrind; \
	 for t in $(UNIT_BIN); do \
	   log=$(BUILD)/valgrind/$$(basename $$t).log; \
	   if valgrind --tool=memcheck --error-exitcode=98 --leak-check=full --show-leak-kinds=all \
	        --errors-for-leak-kinds=all --track-origins=yes --log-file=$$log $$t > /dev/null 2>&1; then \
	     echo "valgrind-fsw: ok   $$t ($$(grep -o 'ERROR SUMMARY: [0-9]* errors' $$log), $$(grep -oE 'total heap usage: [0-9,]+ allocs, [0-9,]+ frees' $$log))"; \
	   else echo "valgrind-fsw: FAIL $$t (see $$log)"; grep -E '^==[0-9]+== (Invalid|Conditional|Use of|[0-9,]+ bytes|ERROR)' $$log | head -20; fail=1; fi; \
	 done; exit $$fail

# ---------------------------------------------------------------- cppcheck + MISRA C:2012
# cppcheck's own checks (warning, style, performance, portability) must report nothing; the MISRA
# addon's findings are counted per rule, and every rule found must be in MISRA_ACCEPTED (accepted
# deviations and tool false positives, each with its rationale in docs/reliability.md) or in
# MISRA_OPEN (real deviations in code under change, reported to the owner of the file, listed in
# docs/reliability.md until fixed). A rule in neither fails the target.
ANALYSIS_DIR   := $(BUILD)/analysis
MISRA_ACCEPTED := 8.7 9.2 9.3 9.4 18.4 20.7
MISRA_OPEN     := 10.8 12.1 15.5
CPPCHECK_SRC    = $(FSW_SRC)

cppcheck: | $(SETUP)       ## cppcheck + MISRA C:2012 addon on fsw: zero cppcheck findings, deviations per rule
	@mkdir -p $(ANALYSIS_DIR)
	@cppcheck --version
	@cppcheck --std=c11 --enable=warning,style,performance,portability --inline-suppr -q \
	   --suppress=missingIncludeSystem -Ifsw/include --addon=misra --cppcheck-build-dir=$(ANALYSIS_DIR) \
	   --template='{file}:{line}: {severity}: {id}: {message}' $(CPPCHECK_SRC) 2> $(ANALYSIS_DIR)/cppcheck.log; \
	 rc=$$?; if [ $$rc -ne 0 ]; then echo "cppcheck: exited $$rc"; cat $(ANALYSIS_DIR)/cppcheck.log; exit 1; fi
	@own=$$(grep -v 'misra-c2012-' $(ANALYSIS_DIR)/cppcheck.log | grep -E '^[^ ]+:[0-9]+: '); \
	 nmis=$$(grep -c 'misra-c2012-' $(ANALYSIS_DIR)/cppcheck.log); \
	 echo "cppcheck: $(words $(CPPCHECK_SRC)) files; cppcheck findings: $$(printf '%s' "$$own" | grep -c . ); MISRA C:2012 deviations: $$nmis"; \
	 echo "  count  rule    files (accepted: $(MISRA_ACCEPTED); open, reported: $(MISRA_OPEN))"; \
	 bad=0; \
	 for r in $$(grep -o 'misra-c2012-[0-9.]*' $(ANALYSIS_DIR)/cppcheck.log | sed 's/misra-c2012-//' | sort -t. -k1,1n -k2,2n -u); do \
	   n=$$(grep -c "misra-c2012-$$r:" $(ANALYSIS_DIR)/cppcheck.log); \
	   files=$$(grep "misra-c2012-$$r:" $(ANALYSIS_DIR)/cppcheck.log | cut -d: -f1 | xargs -n1 basename | sort | uniq -c | awk '{printf "%s%s(%s)", sep, $$2, $$1; sep=" "}'); \
	   if echo " $(MISRA_ACCEPTED) " | grep -q " $$r "; then tag="  accepted"; \
	   elif echo " $(MISRA_OPEN) " | grep -q " $$r "; then tag="  open"; else tag="  NOT ACCEPTED"; bad=1; fi; \
	   printf '  %5d  %-6s  %s%s\n' $$n $$r "$$files" "$$tag"; \
	 done; \
	 if [ -n "$$own" ]; then echo "cppcheck: FAILED: findings of cppcheck itself:"; echo "$$own"; exit 1; fi; \
	 if [ $$bad -ne 0 ]; then echo "cppcheck: FAILED: a MISRA rule outside the accepted deviations (fix it, or document it in docs/reliability.md and MISRA_ACCEPTED)"; \
	   grep -E "misra-c2012-" $(ANALYSIS_DIR)/cppcheck.log | grep -vE "misra-c2012-($$(echo $(MISRA_ACCEPTED) $(MISRA_OPEN) | sed 's/\./\\./g; s/ /|/g')):"; exit 1; fi; \
	 echo "cppcheck: ok (full log: $(ANALYSIS_DIR)/cppcheck.log)"

# ---------------------------------------------------------------- clang-tidy
# Checks: bugprone-*, cert-*, clang-analyzer-*, readability-* except the ones listed (and why) in
# docs/reliability.md. A finding is keyed file:name:check (name = the first quoted name of its
# message: the function, type or call concerned); TIDY_ACCEPTED holds the accepted ones, each
# documented in docs/reliability.md; TIDY_OPEN the reported ones awaiting their owner's fix;
# anything else fails.
TIDY_CHECKS   := -*,bugprone-*,cert-*,clang-analyzer-*,readability-*,-readability-identifier-length,-readability-magic-numbers,-readability-uppercase-literal-suffix,-bugprone-easily-swappable-parameters,-clang-analyzer-security.insecureAPI.DeprecatedOrUnsafeBufferHandling
TIDY_ACCEPTED := fsw.h:fsw_state_t:clang-analyzer-optin.performance.Padding
TIDY_OPEN     :=

clang-tidy: | $(SETUP)     ## clang-tidy on fsw (bugprone, cert, clang-analyzer, readability): zero unaccepted warnings
	@mkdir -p $(ANALYSIS_DIR)
	@clang-tidy --version | head -2 | tail -1
	@clang-tidy --quiet --checks='$(TIDY_CHECKS)' --header-filter='fsw/include/.*' \
	   --config='{CheckOptions: [{key: readability-function-cognitive-complexity.Threshold, value: 25}]}' \
	   $(FSW_SRC) -- -std=c11 -Ifsw/include > $(ANALYSIS_DIR)/clang-tidy.log 2>&1; \
	 awk '/: (warning|error): /{ if (w != "") print w; f=$$1; sub(/:.*/, "", f); n=split(f, p, "/"); f=p[n]; \
	        q=$$0; nm="-"; if (match(q, /\047[^\047]+\047/)) nm=substr(q, RSTART+1, RLENGTH-2); \
	        w=f ":" nm ":"; if (match(q, /\[[A-Za-z0-9.,-]+\]$$/)) { print w substr(q, RSTART+1, RLENGTH-2); w="" } next } \
	      w != "" && match($$0, /\[[A-Za-z0-9.,-]+\]$$/) { print w substr($$0, RSTART+1, RLENGTH-2); w="" }' \
	   $(ANALYSIS_DIR)/clang-tidy.log | sort > $(ANALYSIS_DIR)/clang-tidy.keys; \
	 n=$$(grep -c . $(ANALYSIS_DIR)/clang-tidy.keys); acc=0; opn=0; bad=""; \
	 for f in $$(cat $(ANALYSIS_DIR)/clang-tidy.keys); do \
	   if echo " $(TIDY_ACCEPTED) " | grep -q " $$f "; then acc=$$((acc+1)); echo "  accepted $$f"; \
	   elif echo " $(TIDY_OPEN) " | grep -q " $$f "; then opn=$$((opn+1)); echo "  open     $$f"; \
	   else bad="$$bad $$f"; echo "  NEW      $$f"; fi; done; \
	 echo "clang-tidy: $(words $(FSW_SRC)) files, $$n warnings: $$acc accepted, $$opn open (reported; docs/reliability.md)"; \
	 if [ -n "$$bad" ]; then echo "clang-tidy: FAILED: not accepted:$$bad (full log: $(ANALYSIS_DIR)/clang-tidy.log)"; exit 1; fi; \
	 echo "clang-tidy: ok (full log: $(ANALYSIS_DIR)/clang-tidy.log)"

# ---------------------------------------------------------------- fuzzing
# Targets tests/fuzz/fuzz_{step,table,config}.c (libFuzzer's LLVMFuzzerTestOneInput), built with
# ASan + UBSan against the fsw sources compiled with the same instrumentation plus coverage.
# Engine: libFuzzer (clang -fsanitize=fuzzer) when clang's runtime is installed
# (libclang-rt-14-dev on Debian 12), else tests/fuzz/minifuzz.c, a small coverage-guided engine on
# gcc's -fsanitize-coverage=trace-pc with the same command line; FUZZ_ENGINE=libfuzzer|minifuzz
# forces one. Seeds are generated by tests/fuzz/gen_seeds.c into build/fuzz/seeds/; the working
# corpus grows in build/fuzz/corpus/; crashes land in build/fuzz/artifacts/<target>/ and, once
# fixed, are kept in tests/fuzz/regress/<target>/ (replayed first by every run).
FUZZ_DIR      := $(BUILD)/fuzz
FUZZ_NAMES    := step table config fsw_app
LIBFUZZER_RT  := $(wildcard /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a)
FUZZ_ENGINE   ?= $(if $(LIBFUZZER_RT),libfuzzer,minifuzz)
FUZZ_SAN      := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
ifeq ($(FUZZ_ENGINE),libfuzzer)
FUZZ_CC       := clang
FUZZ_COV      := -fsanitize=fuzzer-no-link
FUZZ_LINK     := -fsanitize=fuzzer
FUZZ_ENGINE_OBJ :=
else
FUZZ_CC       := gcc
FUZZ_SAN      += -fsanitize=float-cast-overflow
FUZZ_COV      := -fsanitize-coverage=trace-pc
FUZZ_LINK     :=
FUZZ_ENGINE_OBJ := $(FUZZ_DIR)/$(FUZZ_ENGINE)/minifuzz.o
endif
FUZZ_OBJ_DIR  := $(FUZZ_DIR)/$(FUZZ_ENGINE)/obj
FUZZ_FSW_OBJ  := $(patsubst %.c,$(FUZZ_OBJ_DIR)/%.o,$(FSW_SRC))
FUZZ_BIN      := $(patsubst %,$(FUZZ_DIR)/$(FUZZ_ENGINE)/fuzz_%,$(FUZZ_NAMES))
FUZZ_HDR      := $(wildcard tests/fuzz/*.h)
FUZZ_SEEDS    := $(FUZZ_DIR)/seeds/.stamp
FUZZ_SHORT_SECONDS ?= 8
FUZZ_SECONDS  ?= 300
FUZZ_OPTS     := -max_len=8192 -timeout=20 -rss_limit_mb=1024 -print_final_stats=1
FUZZ_ENV      := ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
.SECONDARY: $(FUZZ_FSW_OBJ) $(FUZZ_ENGINE_OBJ)

$(FUZZ_OBJ_DIR)/fsw/%.o: fsw/%.c $(FSW_HDR) | $(SETUP)
	@mkdir -p $(@D)
	@$(FUZZ_CC) $(FSW_CFLAGS) $(FUZZ_SAN) $(FUZZ_COV) -c $< -o $@

$(FUZZ_DIR)/minifuzz/minifuzz.o: tests/fuzz/minifuzz.c
	@mkdir -p $(@D)
	@$(FUZZ_CC) -std=c11 -O2 -g -Wall -Wextra -Werror $(FUZZ_SAN) -c $< -o $@

$(FUZZ_DIR)/$(FUZZ_ENGINE)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_HDR) $(FUZZ_FSW_OBJ) $(FUZZ_ENGINE_OBJ)
	@mkdir -p $(@D)
	@echo "fuzz: building $@ ($(FUZZ_ENGINE), $(FUZZ_CC) $(FUZZ_SAN) $(FUZZ_COV))"
	@$(FUZZ_CC) -std=c11 -O1 -g -Wall -Wextra -Werror $(FUZZ_SAN) $(FUZZ_COV) $(FUZZ_LINK) -Ifsw/include -Itests/fuzz \
	  $< $(FUZZ_ENGINE_OBJ) $(FUZZ_FSW_OBJ) -lm -o $@

# The flight app's message handling: the generated LCM decoders, the message boundary and fsw_step
# (fsw/app/boundary.c and the generated C types compiled with the same instrumentation).
FUZZ_APP_OBJ := $(FUZZ_OBJ_DIR)/fsw/app/boundary.o $(FUZZ_OBJ_DIR)/fsw/app/decode.o \
                $(patsubst $(LCMT_C_DIR)/%.c,$(FUZZ_OBJ_DIR)/lcmtypes/%.o,$(filter %sensors_t.c %hazard_site_t.c %param_upload_t.c,$(LCMT_C_SRC)))
$(FUZZ_OBJ_DIR)/fsw/app/decode.o: fsw/app/decode.c fsw/app/decode.h fsw/app/boundary.h $(FSW_HDR) $(LCMT_STAMP) | $(SETUP)
	@mkdir -p $(@D)
	@$(FUZZ_CC) $(FSW_CFLAGS) $(FUZZ_SAN) $(FUZZ_COV) -isystem $(LCMT_C_DIR) $(LCM_CFLAGS) -c $< -o $@
$(FUZZ_OBJ_DIR)/lcmtypes/%.o: $(LCMT_C_DIR)/%.c $(LCMT_STAMP)
	@mkdir -p $(@D)
	@$(FUZZ_CC) -std=c11 -O1 -g $(FUZZ_SAN) $(FUZZ_COV) $(LCM_CFLAGS) -I$(LCMT_C_DIR) -c $< -o $@
$(FUZZ_DIR)/$(FUZZ_ENGINE)/fuzz_fsw_app: tests/fuzz/fuzz_fsw_app.c $(FUZZ_HDR) $(FUZZ_FSW_OBJ) $(FUZZ_APP_OBJ) $(FUZZ_ENGINE_OBJ) $(LCMT_STAMP)
	@mkdir -p $(@D)
	@echo "fuzz: building $@ ($(FUZZ_ENGINE), $(FUZZ_CC) $(FUZZ_SAN) $(FUZZ_COV))"
	@$(FUZZ_CC) -std=c11 -O1 -g -Wall -Wextra -Werror $(FUZZ_SAN) $(FUZZ_COV) $(FUZZ_LINK) -Ifsw/include -Ifsw/app -Itests/fuzz \
	  -isystem $(LCMT_C_DIR) $(LCM_CFLAGS) $< $(FUZZ_ENGINE_OBJ) $(FUZZ_FSW_OBJ) $(FUZZ_APP_OBJ) $(LCM_LIBS) -lm -o $@

$(FUZZ_DIR)/gen_seeds: tests/fuzz/gen_seeds.c $(FUZZ_HDR) $(FSW_LIB)
	@mkdir -p $(@D)
	@$(CC) -std=c11 -O1 -g -Wall -Wextra -Werror -Ifsw/include -Itests/fuzz $< $(FSW_LIB) -lm -o $@

$(FUZZ_SEEDS): $(FUZZ_DIR)/gen_seeds
	@rm -rf $(FUZZ_DIR)/seeds && mkdir -p $(patsubst %,$(FUZZ_DIR)/seeds/%,$(FUZZ_NAMES))
	@$(FUZZ_DIR)/gen_seeds $(FUZZ_DIR)/seeds
	@touch $@

fuzz-build: $(FUZZ_BIN) $(FUZZ_SEEDS) ## build the fuzz targets and their seeds (build/fuzz; engine libFuzzer or minifuzz)

# $(call fuzz_run,name,seconds): replay the regression inputs, then fuzz for that long.
define fuzz_run
	bin=$(FUZZ_DIR)/$(FUZZ_ENGINE)/fuzz_$(1); log=$(FUZZ_DIR)/log/$(1).log; art=$(FUZZ_DIR)/artifacts/$(1)/; \
	 mkdir -p $(FUZZ_DIR)/log $$art $(FUZZ_DIR)/corpus/$(1) $(FUZZ_DIR)/seeds/$(1); \
	 reg=$$(ls tests/fuzz/regress/$(1)/* 2>/dev/null); nreg=$$(printf '%s' "$$reg" | grep -c .); \
	 if [ $$nreg -gt 0 ] && ! $(FUZZ_ENV) $$bin $$reg > $$log.regress 2>&1; then \
	   echo "fuzz $(1): FAIL: a regression input of tests/fuzz/regress/$(1)/ fails again:"; tail -30 $$log.regress; fail=1; \
	 elif $(FUZZ_ENV) $$bin $(FUZZ_OPTS) -max_total_time=$(2) -artifact_prefix=$$art \
	      $(FUZZ_DIR)/corpus/$(1) $(FUZZ_DIR)/seeds/$(1) > $$log 2>&1; then \
	   echo "fuzz $(1) ($(FUZZ_ENGINE)): ok   $$nreg regression inputs replayed; $$(grep -o 'stat::number_of_executed_units: [0-9]*' $$log | awk '{print $$2}') runs in $(2) s, $$(grep -oE 'cov: [0-9]+ ft: [0-9]+' $$log | tail -1), corpus $$(ls $(FUZZ_DIR)/corpus/$(1) | wc -l) inputs"; \
	 else echo "fuzz $(1): FAIL (log $$log); crashing input in $$art:"; grep -E 'fuzz property|ERROR:|runtime error|SUMMARY|Test unit written' $$log | head -20; fail=1; fi
endef

fuzz-short: $(FUZZ_BIN) $(FUZZ_SEEDS) ## replay the fuzz regression inputs and fuzz each target FUZZ_SHORT_SECONDS (8 s)
	@fail=0; $(foreach n,$(FUZZ_NAMES),$(call fuzz_run,$(n),$(FUZZ_SHORT_SECONDS));) exit $$fail

fuzz: $(FUZZ_BIN) $(FUZZ_SEEDS) ## long fuzzing campaign: each target FUZZ_SECONDS (300 s), corpus kept in build/fuzz/corpus
	@fail=0; $(foreach n,$(FUZZ_NAMES),$(call fuzz_run,$(n),$(FUZZ_SECONDS));) exit $$fail

# ---------------------------------------------------------------- coverage (gcov + gcovr)
# fsw compiled with --coverage at -O0 into build/cov/, every unit test linked against it and run,
# then gcovr over fsw/src (the generated table fsw/tables/ is data only and is excluded).
COV_DIR       := $(BUILD)/cov
COV_FSW_OBJ   := $(patsubst %.c,$(COV_DIR)/obj/%.o,$(FSW_SRC))
COV_UNIT_BIN  := $(patsubst tests/unit/%.c,$(COV_DIR)/tests/unit/%,$(UNIT_SRC))
COV_LINE_MIN  := 95
COV_BRANCH_MIN := 90
GCOVR         := .venv/bin/gcovr

$(COV_DIR)/obj/fsw/%.o: fsw/%.c $(FSW_HDR) | $(SETUP)
	@mkdir -p $(@D)
	@$(CC) -std=c11 -O0 -g --coverage -Wall -Wextra -Werror -Ifsw/include -c $< -o $@

$(COV_DIR)/lib/libfsw.a: $(COV_FSW_OBJ)
	@mkdir -p $(@D)
	@rm -f $@
	@ar rcs $@ $^

$(COV_DIR)/tests/unit/%: tests/unit/%.c $(COV_DIR)/lib/libfsw.a $(FSW_HDR) $(UNIT_HDR)
	@mkdir -p $(@D)
	@$(CC) -std=c11 -O0 -g -Wall -Wextra -Werror -Ifsw/include -Ifsw/src -Itests/unit $< $(COV_DIR)/lib/libfsw.a \
	  --coverage $(CMOCKA_LIBS) -lm -o $@

coverage: $(COV_UNIT_BIN) | $(SETUP) ## gcov line and branch coverage of fsw/src by the unit tests (>= 95 % lines, >= 90 % branches)
	@find $(COV_DIR) -name '*.gcda' -delete
	@mkdir -p $(COV_DIR)/html
	@fail=0; for t in $(COV_UNIT_BIN); do $$t > $(COV_DIR)/$$(basename $$t).log 2>&1 || { echo "coverage: $$t FAILED"; grep -E 'FAILED|ERROR|LINE' $(COV_DIR)/$$(basename $$t).log | head -6; fail=1; }; done; \
	 echo $$fail > $(COV_DIR)/tests-failed
	@$(GCOVR) --root . --object-directory $(COV_DIR)/obj --filter 'fsw/src/' --exclude-unreachable-branches \
	   --txt-metric line --txt $(COV_DIR)/lines.txt --txt-summary > /dev/null
	@$(GCOVR) --root . --object-directory $(COV_DIR)/obj --filter 'fsw/src/' --exclude-unreachable-branches \
	   --txt-metric branch --txt $(COV_DIR)/branches.txt --html-details $(COV_DIR)/html/index.html \
	   --fail-under-line $(COV_LINE_MIN) --fail-under-branch $(COV_BRANCH_MIN) --txt-summary > $(COV_DIR)/summary.txt; \
	 rc=$$?; \
	 echo "coverage: lines per file"; sed -n '/^File/,$$p' $(COV_DIR)/lines.txt | grep -v '^---'; \
	 echo "coverage: branches per file"; sed -n '/^File/,$$p' $(COV_DIR)/branches.txt | grep -v '^---'; \
	 grep -E '^(lines|branches):' $(COV_DIR)/summary.txt | sed 's/^/coverage: total /'; \
	 echo "coverage: html report $(COV_DIR)/html/index.html (fsw/tables/ excluded: generated data, no code)"; \
	 if [ $$rc -ne 0 ]; then echo "coverage: FAILED: below $(COV_LINE_MIN) % lines or $(COV_BRANCH_MIN) % branches"; exit 1; fi; \
	 if [ "$$(cat $(COV_DIR)/tests-failed)" != 0 ]; then echo "coverage: FAILED: a unit test failed (above)"; exit 1; fi; \
	 echo "coverage: ok (targets >= $(COV_LINE_MIN) % lines, >= $(COV_BRANCH_MIN) % branches)"

# ---------------------------------------------------------------- flight target: Cortex-M4F
# fsw cross-compiled with arm-none-eabi-gcc for a Cortex-M4F (single-precision FPU: the flight
# code's doubles run in software, see docs/reliability.md), linked into a bare-metal image with
# tools/arm/{startup.c,main.c,link.ld} that calls fsw_init and fsw_step; size report and the
# worst-case stack of the call graph through fsw_step (tools/arm/stack_report.py).
ARM_DIR      := $(BUILD)/arm
ARM_CC       := arm-none-eabi-gcc
ARM_MCU      := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
# The flight code for the M4F images (make arm, make pil): its own warning flags, then -Os (the
# later -O wins over FSW_CFLAGS' -O2: -8.3 KB, every double operation being a soft-float call
# either way) and tools/arm/arm_isfinite.h forced in (isfinite as an exponent test instead of two
# soft-float compares: -3.2 KB). Neither changes a number (IEEE soft-float routines are the same
# calls; -std=c11 keeps -ffp-contract=off); the host build is untouched. FSW_PARAM_NAMES_OFF_BOARD:
# the parameter names and units stay on the ground (fsw/params.h; -5.3 KB). docs/reliability.md.
ARM_FSW_OPT   := -Os -include tools/arm/arm_isfinite.h -DFSW_PARAM_NAMES_OFF_BOARD
ARM_FSW_FLAGS = $(FSW_CFLAGS) $(ARM_FSW_OPT) $(ARM_MCU) --specs=nano.specs -fstack-usage
ARM_FSW_DEP   := tools/arm/arm_isfinite.h
ARM_APP_FLAGS = -std=c11 -O2 -g -Wall -Wextra -Werror -ffunction-sections -fdata-sections -Ifsw/include \
                $(ARM_MCU) --specs=nano.specs -fstack-usage
ARM_FSW_OBJ  := $(patsubst %.c,$(ARM_DIR)/obj/%.o,$(FSW_SRC))
ARM_APP_OBJ  := $(ARM_DIR)/obj/tools/arm/main.o $(ARM_DIR)/obj/tools/arm/startup.o
ARM_ELF      := $(ARM_DIR)/fsw_m4f.elf
ARM_SETUP    := $(ARM_DIR)/.setup-arm-stamp

# `bash tools/setup.sh arm` installs the cross compiler and newlib on a fresh machine (once).
$(ARM_SETUP): tools/setup.sh | $(SETUP)
	@bash tools/setup.sh arm
	@mkdir -p $(@D) && touch $@

$(ARM_DIR)/obj/fsw/%.o: fsw/%.c $(FSW_HDR) $(ARM_FSW_DEP) | $(ARM_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_FSW_FLAGS) -c $< -o $@

$(ARM_DIR)/obj/tools/arm/%.o: tools/arm/%.c $(FSW_HDR) | $(ARM_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_APP_FLAGS) -c $< -o $@

$(ARM_ELF): $(ARM_FSW_OBJ) $(ARM_APP_OBJ) tools/arm/link.ld
	$(ARM_CC) $(ARM_MCU) --specs=nano.specs --specs=nosys.specs -nostartfiles -T tools/arm/link.ld \
	  -Wl,--gc-sections -Wl,-Map=$(ARM_DIR)/fsw_m4f.map $(ARM_APP_OBJ) $(ARM_FSW_OBJ) -lm -lc -lgcc -o $@

# The size goal of issue 12 is 64 KiB of .text (--text-goal: the distance is printed); the limit
# that fails (--text-max) is 80 KiB, a guard on growth, until the flight code takes the rest (with
# -Os and the isfinite test the image is ~78 KiB: fsw code ~47 KB, parameter table 8.7 KB, braking
# table 4.1 KB, libm 15.6 KB, libgcc 2.3 KB; what 64 KiB takes: docs/reliability.md). RAM 16 KiB.
# Before the size report: the ARM flight objects hold no writable data and call no heap (the host
# nm-check, on the objects as the M4F build compiles them) and tools/arm/arm_isfinite.h agrees with
# the C library's isfinite (tools/arm/isfinite_check.c, on the host).
ARM_TEXT_GOAL := 65536
ARM_TEXT_MAX  := 81920
ARM_ISFIN_CHK := $(ARM_DIR)/isfinite_check
$(ARM_ISFIN_CHK): tools/arm/isfinite_check.c tools/arm/arm_isfinite.h
	@mkdir -p $(@D)
	$(CC) -std=c11 -O2 -Wall -Wextra -Werror -Itools/arm $< -o $@

arm: $(ARM_ELF) $(ARM_ISFIN_CHK) ## Cortex-M4F bare-metal image of fsw: size (.text/.data/.bss) and worst-case stack through fsw_step
	@arm-none-eabi-gcc --version | head -1
	@$(ARM_ISFIN_CHK)
	@bad=$$(arm-none-eabi-nm -A $(ARM_FSW_OBJ) | grep -E ' U (malloc|calloc|realloc|free|strdup)$$'); \
	 [ -z "$$bad" ] || { echo "arm: FAILED: heap use in the ARM flight objects:"; echo "$$bad"; exit 1; }; \
	 rw=$$(arm-none-eabi-nm -A $(ARM_FSW_OBJ) | grep -E ' [bBdDgGsSC] '); \
	 [ -z "$$rw" ] || { echo "arm: FAILED: writable data in the ARM flight objects:"; echo "$$rw"; exit 1; }; \
	 echo "arm: nm: the $(words $(ARM_FSW_OBJ)) ARM flight objects have no heap calls and no writable data or bss symbols"
	@python3 tools/arm/stack_report.py --elf $(ARM_ELF) --su-dir $(ARM_DIR)/obj --root fsw_step --root main \
	   --objdump arm-none-eabi-objdump --size arm-none-eabi-size --text-max $(ARM_TEXT_MAX) --text-goal $(ARM_TEXT_GOAL) \
	   --ram-max 16384 --map $(ARM_DIR)/fsw_m4f.map

# ---------------------------------------------------------------- bench-fsw (callgrind)
# tools/bench_fsw/bench_fsw.cpp flies the default landing (libfsw + libplant, as build/bin/land)
# and brackets each fsw_step for callgrind; tools/bench_fsw/bench_report.py runs it under
# valgrind twice (per-step counts streamed through a FIFO; an aggregate profile for
# callgrind_annotate) and prints mean, worst, the phase of the worst step and where the cost is.
BENCH_DIR := $(BUILD)/bench
BENCH_BIN := $(BENCH_DIR)/bench_fsw

$(BENCH_BIN): tools/bench_fsw/bench_fsw.cpp $(BUILD)/obj/sil/app/harness.o $(PLANT_LIB) $(FSW_LIB)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS_SIL) -Isil/app -Wl,-z,now $< $(BUILD)/obj/sil/app/harness.o $(PLANT_LIB) $(FSW_LIB) $(PLANT_LDLIBS) -o $@

bench-fsw: $(BENCH_BIN)    ## instructions per fsw_step over a landing (valgrind callgrind): mean, worst, phase of the worst (~2 min)
	@python3 tools/bench_fsw/bench_report.py --bench $(BENCH_BIN) --scenario sil/scenarios/default.toml \
	   --out-dir $(BENCH_DIR) --mean-max 30000 --worst-max 100000

TEST_TARGETS += sanitize-fsw fuzz-short
