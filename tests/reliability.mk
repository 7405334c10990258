# tests/reliability.mk - included by the Makefile: fuzzing and valgrind (issue 6).
#   make fuzz [FUZZ_SECONDS=60]   each libFuzzer target in tests/fuzz for FUZZ_SECONDS
#   make memcheck                 the command-line tests with ./dhsolve under valgrind memcheck
#   make test SANITIZE=1          (Makefile) the whole suite built with ASan and UBSan
.PHONY: fuzz fuzz-build memcheck clean-reliability

FUZZ_SECONDS  ?= 60
FUZZ_BUILD    := build-fuzz
FUZZ_CC       ?= clang
FUZZ_CXX      ?= clang++
FUZZ_SAN      := -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined \
                 -fno-omit-frame-pointer
FUZZ_CFLAGS   := -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -g -O1 -MMD -MP $(FUZZ_SAN) -Isrc
FUZZ_CXXFLAGS := -std=c++17 -g -O1 -MMD -MP $(FUZZ_SAN) -isystem /usr/include/eigen3
# the modules a target reaches: the parser and compiler, the records, the kernels they feed
FUZZ_OBJ      := $(patsubst %,$(FUZZ_BUILD)/%.o,robotfile model records kin rank svd out numio la_eigen)
FUZZ_BIN      := $(patsubst tests/fuzz/fuzz_%.c,$(FUZZ_BUILD)/fuzz_%,$(wildcard tests/fuzz/fuzz_*.c))
# the LCM packet check (fuzz_lcm) also needs the LCM edge and the generated message code
FUZZ_LCM_OBJ  := $(FUZZ_BUILD)/lcmio.o $(FUZZ_BUILD)/udpm_recv.o $(LCM_TYPES:src/%.lcm=$(FUZZ_BUILD)/gen/%.o)
FUZZ_CFLAGS   += -I$(GEN_C)

$(FUZZ_BUILD)/%.o: src/%.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_BUILD)/%.o: src/%.cpp
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(FUZZ_CXXFLAGS) -c $< -o $@

$(FUZZ_BUILD)/gen/%.o: $(GEN_C)/%.c $(GEN_H)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_BUILD)/lcmio.o: $(GEN_H)
$(FUZZ_BUILD)/fuzz_lcm: $(FUZZ_LCM_OBJ)
$(FUZZ_BUILD)/fuzz_lcm: FUZZ_LIBS = $(FUZZ_LCM_OBJ) $(LCM_LIBS) -lpthread
# serve's udpm receiver (datagrams, reassembly) feeding the same check
$(FUZZ_BUILD)/fuzz_udpm: $(FUZZ_LCM_OBJ)
$(FUZZ_BUILD)/fuzz_udpm: FUZZ_LIBS = $(FUZZ_LCM_OBJ) $(LCM_LIBS) -lpthread

$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_OBJ)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -c $< -o $@.o
	$(FUZZ_CXX) -fsanitize=fuzzer,address,undefined $@.o $(FUZZ_OBJ) $(FUZZ_LIBS) -o $@ -lm

# URDF import (fuzz_urdf): urdfdom through the shim, the DH frames, the writer
FUZZ_URDF_OBJ := $(patsubst %,$(FUZZ_BUILD)/%.o,urdf_io urdf_in urdf_out)
$(FUZZ_BUILD)/fuzz_urdf: $(FUZZ_URDF_OBJ)
$(FUZZ_BUILD)/fuzz_urdf: FUZZ_LIBS = $(FUZZ_URDF_OBJ) $(URDF_LIBS)

.SECONDARY: $(FUZZ_OBJ) $(FUZZ_LCM_OBJ) $(FUZZ_URDF_OBJ)
fuzz-build: $(FUZZ_BIN)

fuzz: $(FUZZ_BIN)
	@tests/fuzz/run.sh $(FUZZ_SECONDS) $(FUZZ_BUILD) $(FUZZ_BIN)

# valgrind over the tests that run the binary: every dhsolve they start runs under memcheck
# (tests/memcheck.sh, a private copy of ./dhsolve, tests/memcheck.supp for the libraries'
# leaks); a report in build/memcheck fails the pass
MEMCHECK_DIR := build/memcheck
memcheck: dhsolve $(TEST_BIN) pydeps
	@rm -rf $(MEMCHECK_DIR) && mkdir -p $(MEMCHECK_DIR) && cp dhsolve $(MEMCHECK_DIR)/dhsolve
	@for t in tests/test_*.sh tests/test_*.py; do \
	  case $$t in *.py) run=.venv/bin/python ;; *) run=sh ;; esac; \
	  REPLAY_CORPUS_MAX=40 MEMCHECK_SUPP=$(CURDIR)/tests/memcheck.supp DHSOLVE=$(CURDIR)/tests/memcheck.sh MEMCHECK_BIN=$(CURDIR)/$(MEMCHECK_DIR)/dhsolve MEMCHECK_DIR=$(CURDIR)/$(MEMCHECK_DIR) \
	    $$run $$t > $(MEMCHECK_DIR)/$$(basename $$t).tap 2>&1; \
	  printf '%-36s %4d passed, %d failed\n' $$t $$(grep -c '^ok ' $(MEMCHECK_DIR)/$$(basename $$t).tap) \
	    $$(grep -c '^not ok ' $(MEMCHECK_DIR)/$$(basename $$t).tap); \
	done; \
	runs=$$(ls $(MEMCHECK_DIR) | grep -c '^vg\.'); bad=$$(grep -l '^==[0-9]*== ' $(MEMCHECK_DIR)/vg.* | wc -l); \
	echo "memcheck: $$runs runs of dhsolve under valgrind, $$bad with errors"; \
	for f in $$(grep -l '^==[0-9]*== ' $(MEMCHECK_DIR)/vg.* | head -5); do echo "== $$f"; head -40 $$f; done; \
	[ $$bad -eq 0 ]

clean-reliability:
	rm -rf $(FUZZ_BUILD)
clean: clean-reliability

-include $(wildcard $(FUZZ_BUILD)/*.d $(FUZZ_BUILD)/gen/*.d)
