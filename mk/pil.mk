# Processor-in-the-loop (issue 14, docs/pil.md): the flight library on an emulated Cortex-M4F
# (QEMU mps2-an386) flies the LCM landing through a serial link; a host bridge speaks LCM in the
# flight app's place. The ARM compiler and flags are those of mk/reliability.mk (ARM_*).
PIL_DIR      := $(BUILD)/pil
PIL_GEN      := $(PIL_DIR)/gen
PIL_CODEC    := $(PIL_GEN)/pil_codec.c $(PIL_GEN)/pil_codec.h
PIL_HDR      := $(wildcard tools/pil/*.h) $(PIL_GEN)/pil_codec.h
PIL_ELF      := $(PIL_DIR)/fsw_m4f_pil.elf
PIL_BRIDGE   := $(PIL_DIR)/pil-bridge
QEMU         := qemu-system-arm
PIL_LINK_SRC := tools/pil/link.c tools/pil/target.c

# The codec follows fsw.h: regenerated whenever a flight header or the generator changes.
$(PIL_GEN)/pil_codec.h: tools/pil/gen_codec.py $(FSW_HDR) | $(SETUP)
	@python3 tools/pil/gen_codec.py --header fsw/include/fsw/fsw.h --root fsw_input_t --root fsw_output_t \
	   --cc $(CC) --cflags=-Ifsw/include --out-dir $(PIL_GEN)
$(PIL_GEN)/pil_codec.c: $(PIL_GEN)/pil_codec.h

# ---- target image. The ARM compiler and flags of mk/reliability.mk (ARM_CC, ARM_MCU, ARM_FSW_FLAGS,
# ARM_APP_FLAGS: used in recipes only, so the include order of the fragments does not matter); the
# objects go to build/pil/obj/ (the flight sources compiled exactly as `make arm` compiles them).
PIL_OBJ      := $(PIL_DIR)/obj
PIL_SETUP    := $(PIL_DIR)/.setup-pil-stamp
PIL_ARM_INC  := -Itools/pil -I$(PIL_GEN)
PIL_FSW_OBJ  := $(patsubst %.c,$(PIL_OBJ)/%.o,$(FSW_SRC))
PIL_ARM_OBJ  := $(PIL_OBJ)/pil/link.o $(PIL_OBJ)/pil/target.o $(PIL_OBJ)/pil/pil_codec.o \
                $(PIL_OBJ)/tools/arm/pil_main.o $(PIL_OBJ)/tools/arm/startup.o

# `bash tools/setup.sh arm` installs the cross compiler, newlib and QEMU on a fresh machine (once).
$(PIL_SETUP): tools/setup.sh | $(SETUP)
	@bash tools/setup.sh arm
	@for t in $(QEMU) arm-none-eabi-gcc; do command -v $$t > /dev/null || { echo "pil: $$t missing after tools/setup.sh arm"; exit 1; }; done
	@mkdir -p $(@D) && touch $@

$(PIL_OBJ)/fsw/%.o: fsw/%.c $(FSW_HDR) $(ARM_FSW_DEP) | $(PIL_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_FSW_FLAGS) -c $< -o $@
$(PIL_OBJ)/pil/%.o: tools/pil/%.c $(PIL_HDR) $(FSW_HDR) $(ARM_FSW_DEP) | $(PIL_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_FSW_FLAGS) $(PIL_ARM_INC) -c $< -o $@
$(PIL_OBJ)/pil/pil_codec.o: $(PIL_GEN)/pil_codec.c $(PIL_HDR) $(FSW_HDR) $(ARM_FSW_DEP) | $(PIL_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_FSW_FLAGS) $(PIL_ARM_INC) -c $< -o $@
$(PIL_OBJ)/tools/arm/%.o: tools/arm/%.c $(PIL_HDR) $(FSW_HDR) | $(PIL_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_APP_FLAGS) $(PIL_ARM_INC) -c $< -o $@

$(PIL_ELF): $(PIL_FSW_OBJ) $(PIL_ARM_OBJ) tools/arm/link_mps2.ld tools/arm/sections.ld
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_MCU) --specs=nano.specs --specs=nosys.specs -nostartfiles -T tools/arm/link_mps2.ld \
	  -Wl,--gc-sections -Wl,-Map=$(PIL_DIR)/fsw_m4f_pil.map $(PIL_ARM_OBJ) $(PIL_FSW_OBJ) -lm -lc -lgcc -o $@
	@arm-none-eabi-size $@

# The PIL image is make arm's flight code plus the link, the codec and the parameter upload
# (~4.6 KB): its .text limit is make arm's (ARM_TEXT_MAX, mk/reliability.mk) plus 8 KiB.
PIL_TEXT_MAX := 90112
.PHONY: pil-image
pil-image: $(PIL_ELF)      ## the PIL flight image for QEMU mps2-an386 (build/pil/fsw_m4f_pil.elf): size and worst-case stack
	@python3 tools/arm/stack_report.py --elf $(PIL_ELF) --su-dir $(PIL_OBJ) --root fsw_step --root main \
	   --objdump arm-none-eabi-objdump --size arm-none-eabi-size --text-max $(PIL_TEXT_MAX) --ram-max 16384 \
	   --map $(PIL_DIR)/fsw_m4f_pil.map

# ---- host bridge: the flight app's boundary and decoders (fsw/app/boundary.c, decode.c: the objects
# `make sil` builds), the link's host side, LCM.
PIL_HOST_CFLAGS = -std=c11 -O2 -g -Wall -Wextra -Wshadow -Werror -Ifsw/include -Ifsw/app -Itools/pil -I$(PIL_GEN) \
                  -isystem $(LCMT_C_DIR) $(LCM_CFLAGS)
PIL_HOST_OBJ := $(PIL_DIR)/host/link.o $(PIL_DIR)/host/host.o $(PIL_DIR)/host/pil_codec.o
$(PIL_DIR)/host/%.o: tools/pil/%.c $(PIL_HDR) $(FSW_HDR) $(LCMT_STAMP) | $(SETUP)
	@mkdir -p $(@D)
	$(CC) $(PIL_HOST_CFLAGS) -c $< -o $@
$(PIL_DIR)/host/pil_codec.o: $(PIL_GEN)/pil_codec.c $(PIL_HDR) $(FSW_HDR) | $(SETUP)
	@mkdir -p $(@D)
	$(CC) $(PIL_HOST_CFLAGS) -c $< -o $@
$(PIL_BRIDGE): $(PIL_DIR)/host/bridge.o $(PIL_HOST_OBJ) $(BUILD)/obj/fsw/app/boundary.o $(BUILD)/obj/fsw/app/decode.o \
               $(BUILD)/obj/fsw/app/telemetry_pack.o $(BUILD)/obj/fsw/app/args.o \
               $(FSW_LIB) $(LCMT_C_LIB)
	$(CC) -o $@ $^ $(LCM_LIBS) -lm

# ---- tests
PIL_LOCKSTEP := $(PIL_DIR)/tests/pil_lockstep
PIL_UNIT     := $(PIL_DIR)/tests/test_link
$(PIL_UNIT): tests/pil/test_link.c tools/pil/link.c tools/pil/target.c $(PIL_GEN)/pil_codec.c $(PIL_HDR) $(FSW_LIB) tests/unit/test_util.h
	@mkdir -p $(@D)
	$(CC) -std=c11 -O1 -g -Wall -Wextra -Werror -Ifsw/include -Itools/pil -I$(PIL_GEN) -Itests/unit $< tools/pil/link.c \
	  tools/pil/target.c $(PIL_GEN)/pil_codec.c $(FSW_LIB) $(CMOCKA_LIBS) -lm -o $@
$(PIL_LOCKSTEP): tests/pil/pil_lockstep.c $(PIL_HOST_OBJ) $(FSW_LIB) $(PIL_HDR)
	@mkdir -p $(@D)
	$(CC) $(PIL_HOST_CFLAGS) $< $(PIL_HOST_OBJ) $(FSW_LIB) -lm -o $@

.PHONY: pil-build pil pil-test pil-test-short
pil-build: $(PIL_ELF) $(PIL_BRIDGE) $(PIL_LOCKSTEP) sil-build ## build the PIL image, the bridge and its tests (and the LCM landing's processes)

pil-test-short: $(PIL_ELF) $(PIL_LOCKSTEP) $(PIL_UNIT) ## PIL: link/codec unit tests, then in QEMU target vs host fsw_step, parameter upload, every link fault (~25 s; in make test)
	@$(PY) -m pytest -q tests/pil/test_gen_codec.py
	@$(PIL_UNIT)
	@bash tests/pil/run_lockstep.sh --elf $(PIL_ELF) --test $(PIL_LOCKSTEP) --steps 300 --timeout-s 120

# `make pil`: the landing of SCENARIO flown by the image in QEMU (~5 min on this 2-core machine:
# QEMU's UART moves one byte per main-loop turn; the target's own time is measured, not the wall).
PIL_TIMEOUT_S ?= 1200
pil: pil-build             ## the LCM landing flown by the Cortex-M4F image in QEMU (SCENARIO=, SPEED=): build/pil/report.json, timing.json
	@bash tools/pil/pil_run.sh --scenario $(SCENARIO) --speed $(SPEED) --out $(PIL_DIR) --timeout-s $(PIL_TIMEOUT_S) \
	   $(foreach s,$(FSW_SET),--fsw-set $(s))

# `make pil-test`: the host landing (build/bin/fsw) and the PIL landing of the default scenario, the
# latter with a recoverable fault of each kind injected on the serial link; they must agree
# (tools/pil/compare.py) and every fault must be detected; then the short test. ~6 min.
PIL_TEST_DIR    := $(PIL_DIR)/test
PIL_TEST_FAULTS := drop-up:1000,corrupt-up:5000,dup-up:9000,drop-down:15000,corrupt-down:20813,dup-down:24000
pil-test: pil-build        ## PIL landing vs host landing (phases, times, fuel, drift) with link faults injected, then pil-test-short (~6 min)
	@echo "pil-test: host landing (build/bin/fsw) -> $(PIL_TEST_DIR)/host"
	@bash tools/sil_run.sh --scenario sil/scenarios/default.toml --out $(PIL_TEST_DIR)/host --quiet > $(PIL_TEST_DIR).host.log 2>&1 || \
	   { tail -20 $(PIL_TEST_DIR).host.log; exit 1; }
	@echo "pil-test: PIL landing (Cortex-M4F in QEMU), link faults $(PIL_TEST_FAULTS) -> $(PIL_TEST_DIR)/pil"
	@bash tools/pil/pil_run.sh --scenario sil/scenarios/default.toml --out $(PIL_TEST_DIR)/pil --quiet \
	   --timeout-s $(PIL_TIMEOUT_S) --link-fault $(PIL_TEST_FAULTS) > $(PIL_TEST_DIR).pil.log 2>&1; rc=$$?; \
	   tail -3 $(PIL_TEST_DIR).pil.log; [ $$rc -eq 0 ] || { echo "pil-test: the PIL landing failed (exit $$rc)"; exit 1; }
	@python3 tools/pil/compare.py --host $(PIL_TEST_DIR)/host --pil $(PIL_TEST_DIR)/pil --out $(PIL_TEST_DIR)/agreement.json \
	   --link $(PIL_TEST_DIR)/pil/link.json --faults $(PIL_TEST_FAULTS)
	@$(MAKE) --no-print-directory pil-test-short

TEST_TARGETS += pil-test-short

# `make pil-libm`: which libm functions differ in the last bits between newlib on the target and
# glibc on the host, and their cost on the target (tests/pil/libm_probe.c, tools/pil/libm_compare.py).
PIL_LIBM := $(PIL_DIR)/libm
$(PIL_LIBM)/probe.elf: tests/pil/libm_probe.c $(PIL_OBJ)/tools/arm/startup.o tools/arm/link_mps2.ld | $(PIL_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_MCU) -std=c11 -O2 -g -Wall -Wextra -Werror --specs=nano.specs --specs=nosys.specs -nostartfiles \
	  -T tools/arm/link_mps2.ld $< $(PIL_OBJ)/tools/arm/startup.o -lm -lc -lgcc -o $@
$(PIL_LIBM)/probe-host: tests/pil/libm_probe.c
	@mkdir -p $(@D)
	$(CC) -std=c11 -O2 -g -Wall -Wextra -Werror $< -lm -o $@
.PHONY: pil-libm
pil-libm: $(PIL_LIBM)/probe.elf $(PIL_LIBM)/probe-host ## newlib (target) vs glibc (host): results that differ per libm function (ulp), cost per call
	@$(PIL_LIBM)/probe-host > $(PIL_LIBM)/host.txt
	@rm -f $(PIL_LIBM)/target.txt; timeout -k 5 120 $(QEMU) -M mps2-an386 -cpu cortex-m4 -display none -monitor none \
	   -icount shift=0 -kernel $(PIL_LIBM)/probe.elf -serial file:$(PIL_LIBM)/target.txt > $(PIL_LIBM)/qemu.out 2>&1 & q=$$!; \
	 for i in $$(seq 1200); do grep -q '^end' $(PIL_LIBM)/target.txt 2>/dev/null && break; sleep 0.1; done; \
	 kill $$q 2>/dev/null; wait $$q 2>/dev/null; true
	@python3 tools/pil/libm_compare.py --target $(PIL_LIBM)/target.txt --host $(PIL_LIBM)/host.txt --json $(PIL_LIBM)/libm.json

# `make pil-profile`: where the worst step's instructions go. The image built with PIL_PROFILE
# (tools/arm/pil_profile.h: SysTick samples the PC every 400 instructions during fsw_step) flies the
# landing; tools/pil/profile_report.py maps the slowest step's samples to functions. ~5 min.
PIL_PROF_DIR := $(PIL_DIR)/profile
PIL_PROF_ELF := $(PIL_PROF_DIR)/fsw_m4f_pil_profile.elf
$(PIL_PROF_DIR)/pil_main.o: tools/arm/pil_main.c tools/arm/pil_profile.h $(PIL_HDR) $(FSW_HDR) | $(PIL_SETUP)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_APP_FLAGS) -DPIL_PROFILE $(PIL_ARM_INC) -c $< -o $@
$(PIL_PROF_ELF): $(PIL_FSW_OBJ) $(filter-out %/pil_main.o,$(PIL_ARM_OBJ)) $(PIL_PROF_DIR)/pil_main.o tools/arm/link_mps2.ld
	$(ARM_CC) $(ARM_MCU) --specs=nano.specs --specs=nosys.specs -nostartfiles -T tools/arm/link_mps2.ld -Wl,--gc-sections -Wl,-Map=$@.map \
	  $(PIL_PROF_DIR)/pil_main.o $(filter-out %/pil_main.o,$(PIL_ARM_OBJ)) $(PIL_FSW_OBJ) -lm -lc -lgcc -o $@
.PHONY: pil-profile
pil-profile: $(PIL_PROF_ELF) pil-build ## per-function profile of the slowest fsw_step on the target (sampling build, ~5 min)
	@bash tools/pil/pil_run.sh --elf $(PIL_PROF_ELF) --scenario $(SCENARIO) --out $(PIL_PROF_DIR)/landing --quiet \
	   --timeout-s $(PIL_TIMEOUT_S) > $(PIL_PROF_DIR)/landing.log 2>&1 || { tail -20 $(PIL_PROF_DIR)/landing.log; exit 1; }
	@python3 tools/pil/profile_report.py --elf $(PIL_PROF_ELF) --console $(PIL_PROF_DIR)/landing/target.out \
	   --json $(PIL_PROF_DIR)/profile.json
