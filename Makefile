# senko -- top-level build.  `make` builds the programs, `make test` runs every
# test, `make demo` renders scenes/fig7d.scn, `make bench` measures.
#
# Layout of the build (BUILD, default build/):
#   $(BUILD)/fw/*.o      firmware objects (freestanding, no floating point)
#   $(BUILD)/emu/*.o     the machine          $(BUILD)/host/*.o  host tools
#   $(BUILD)/lib{fw,emu,host}.a               $(BUILD)/senko-*   programs
#   $(BUILD)/san/...     the same built with ASan + UBSan; the tests use these
#
# A source file named senko-NAME.c is the main of program $(BUILD)/senko-NAME.
# A test tests/test_NAME.c may name the objects it links with a line
#   /* test-objs: fw/fixed fw/core emu/machine */
# (else it links all three libraries) and extra linker flags with
#   /* test-ldflags: -Wl,--wrap=libusb_open */

BUILD ?= build
CC ?= cc
CLANG ?= clang
OPT ?= -O2

WARN := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
BASE_CFLAGS := -std=c11 $(OPT) -g $(WARN) -MMD -MP -Ifirmware -Iemu -Ihost
# The firmware is freestanding and integer-only: -mgeneral-regs-only makes any
# floating point a compile error; -fno-builtin and -fno-tree-loop-distribute-
# patterns keep the compiler from calling memset/memcpy behind our back.
# FW_OPT: the firmware is the timed code; -O3 (inlining and unrolling of the
# pass 2 loops) is ~6% fewer instructions on fig7d than -O2 (make bench).
FW_OPT ?= -O3
FW_CFLAGS := $(FW_OPT) -ffreestanding -fno-builtin -mgeneral-regs-only -fno-stack-protector \
	-fno-strict-aliasing -fno-tree-loop-distribute-patterns -fno-common
HOST_CFLAGS := -D_GNU_SOURCE $(shell pkg-config --cflags libpng libusb-1.0 sdl2 2>/dev/null)
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# libfec (Phil Karn's Reed-Solomon codes): the link's forward error correction
LIBS := $(shell pkg-config --libs libpng libusb-1.0 sdl2 2>/dev/null || echo -lpng -lusb-1.0 -lSDL2) -lfec -lutil -lpthread -lm
TEST_LIBS := -lcmocka $(LIBS)

FW_SRC := $(wildcard firmware/*.c)
EMU_SRC := $(filter-out emu/senko-%.c,$(wildcard emu/*.c))
HOST_SRC := $(filter-out host/senko-%.c,$(wildcard host/*.c))
PROG_SRC := $(wildcard emu/senko-*.c host/senko-*.c)
PROGS := $(patsubst %.c,$(BUILD)/%,$(notdir $(PROG_SRC)))
TEST_SRC := $(wildcard tests/test_*.c)
TESTS := $(patsubst tests/%.c,$(BUILD)/san/%,$(TEST_SRC))

.PHONY: all deps test demo bench fuzz clean check-firmware san
all: $(PROGS)

# ---- objects: normal and sanitized -------------------------------------------
# (every object depends on the Makefile: a change of flags rebuilds it)
define objrules # $(1) = prefix dir under BUILD ("" or "san/"), $(2) = extra flags
$(BUILD)/$(1)fw/%.o: firmware/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(FW_CFLAGS) $(2) -c $$< -o $$@
$(BUILD)/$(1)emu/%.o: emu/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) $(2) -c $$< -o $$@
$(BUILD)/$(1)host/%.o: host/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) $(2) -c $$< -o $$@
$(BUILD)/$(1)tests/%.o: tests/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) -Wno-missing-prototypes $(2) -c $$< -o $$@
$(BUILD)/$(1)libfw.a: $(patsubst firmware/%.c,$(BUILD)/$(1)fw/%.o,$(FW_SRC))
	@rm -f $$@; ar rcs $$@ $$^
$(BUILD)/$(1)libemu.a: $(patsubst emu/%.c,$(BUILD)/$(1)emu/%.o,$(EMU_SRC))
	@rm -f $$@; ar rcs $$@ $$^
$(BUILD)/$(1)libhost.a: $(patsubst host/%.c,$(BUILD)/$(1)host/%.o,$(HOST_SRC))
	@rm -f $$@; ar rcs $$@ $$^
$(BUILD)/$(1)senko-%: $(BUILD)/$(1)emu/senko-%.o $(BUILD)/$(1)libemu.a $(BUILD)/$(1)libhost.a $(BUILD)/$(1)libfw.a
	$$(CC) $(2) -o $$@ $$^ $$(LIBS)
$(BUILD)/$(1)senko-%: $(BUILD)/$(1)host/senko-%.o $(BUILD)/$(1)libhost.a $(BUILD)/$(1)libemu.a $(BUILD)/$(1)libfw.a
	$$(CC) $(2) -o $$@ $$^ $$(LIBS)
endef
$(eval $(call objrules,,))
$(eval $(call objrules,san/,$(SAN_FLAGS)))

# senko-emu as users run it links statically (EMU_LDFLAGS): no dynamic
# loader, no relocations at start-up -- about 1.6 ms of fig7d's whole run,
# scene to PNG (docs/benchmarks.md).  `make EMU_LDFLAGS=` links it like the
# other programs.  It needs only libpng, zlib, libfec and libc (libpng-dev
# and libfec-dev bring their archives); its sanitized build (san/) stays
# dynamic.
EMU_LDFLAGS ?= -static
EMU_LIBS := $(shell pkg-config --libs --static libpng 2>/dev/null || echo -lpng16 -lz -lm) -lfec -lutil -lpthread -lm
$(BUILD)/senko-emu: $(BUILD)/emu/senko-emu.o $(BUILD)/libemu.a $(BUILD)/libhost.a $(BUILD)/libfw.a
	$(CC) $(EMU_LDFLAGS) -o $@ $^ $(if $(EMU_LDFLAGS),$(EMU_LIBS),$(LIBS))

san: $(patsubst %.c,$(BUILD)/san/%,$(notdir $(PROG_SRC)))

# ---- tests -------------------------------------------------------------------
# Objects a test names in its test-objs line, else the three libraries.
test_objs = $(or $(foreach o,$(shell sed -n 's|^/\* *test-objs: *\(.*\)\*/.*|\1|p' $(1)),$(BUILD)/san/$(o).o),\
	$(BUILD)/san/libemu.a $(BUILD)/san/libhost.a $(BUILD)/san/libfw.a)
test_ldflags = $(shell sed -n 's|^/\* *test-ldflags: *\(.*\)\*/.*|\1|p' $(1))
define testrule
$(BUILD)/san/$(1): $(BUILD)/san/tests/$(1).o $(call test_objs,tests/$(1).c)
	$$(CC) $(SAN_FLAGS) -o $$@ $$(filter %.o %.a,$$^) $(call test_ldflags,tests/$(1).c) $$(TEST_LIBS)
endef
$(foreach t,$(TEST_SRC),$(eval $(call testrule,$(basename $(notdir $(t))))))

deps:
	@sh tools/deps.sh

test: deps
	@$(MAKE) --no-print-directory all san $(TESTS)
	@BUILD=$(BUILD) sh tests/run.sh

check-firmware: $(BUILD)/libfw.a
	@sh tests/check_firmware.sh $(BUILD)

demo: deps
	@$(MAKE) --no-print-directory all
	@mkdir -p out
	@sh tools/demo.sh $(BUILD)

bench: deps
	@$(MAKE) --no-print-directory all
	@sh tools/bench.sh $(BUILD)

fuzz: deps
	@$(MAKE) --no-print-directory $(FUZZ_TARGETS)
	@sh tools/fuzz.sh $(BUILD)

# libFuzzer targets (clang): the host's link decoder (tests/fuzz_proto.c) and
# the firmware's scene reader on the hw.h double (tests/fuzz_scene.c)
FUZZ_TARGETS := $(BUILD)/fuzz-proto $(BUILD)/fuzz-scene
FUZZ_FLAGS := -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=fuzzer,address,undefined \
	-fno-sanitize-recover=undefined
FUZZ_PROTO_SRC := tests/fuzz_proto.c host/proto_frame.c host/proto_msg.c \
	host/proto_line.c host/proto_rx.c host/proto_tx.c
FUZZ_SCENE_SRC := tests/fuzz_scene.c firmware/scene.c firmware/lex.c \
	firmware/core.c firmware/io.c firmware/fixed.c
# (the CRC, a table loop without decisions, is built without coverage hooks:
# they were a third of the target's time)
$(BUILD)/fuzz-proto_crc.o: host/proto_crc.c host/proto.h Makefile
	@mkdir -p $(@D)
	$(CLANG) -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=address,undefined -fno-sanitize-recover=undefined \
		-Ihost -c -o $@ $<
$(BUILD)/fuzz-proto: $(FUZZ_PROTO_SRC) $(BUILD)/fuzz-proto_crc.o host/proto.h Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) -Ihost -o $@ $(FUZZ_PROTO_SRC) $(BUILD)/fuzz-proto_crc.o -lfec -lpthread
# (the hw.h double is the harness, not the target: sanitized, but without
# coverage hooks, so that filling a fresh 48 kW core costs microseconds)
$(BUILD)/fuzz-hw_double.o: tests/hw_double.c tests/hw_double.h firmware/hw.h Makefile
	@mkdir -p $(@D)
	$(CLANG) -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=address,undefined -fno-sanitize-recover=undefined \
		-Ifirmware -Itests -c -o $@ $<
$(BUILD)/fuzz-scene: $(FUZZ_SCENE_SRC) $(BUILD)/fuzz-hw_double.o $(wildcard firmware/*.h) Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) -Ifirmware -Itests -o $@ $(FUZZ_SCENE_SRC) $(BUILD)/fuzz-hw_double.o
# the same targets with source-based coverage (FUZZ_COVERAGE=1 sh tools/fuzz.sh: line
# coverage of the corpus with llvm-cov)
FUZZ_COV_FLAGS := -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=fuzzer -fprofile-instr-generate \
	-fcoverage-mapping
$(BUILD)/fuzz-proto-cov: $(FUZZ_PROTO_SRC) host/proto.h Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_COV_FLAGS) -Ihost -o $@ $(FUZZ_PROTO_SRC) host/proto_crc.c -lfec -lpthread
$(BUILD)/fuzz-scene-cov: $(FUZZ_SCENE_SRC) tests/hw_double.c $(wildcard firmware/*.h) Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_COV_FLAGS) -Ifirmware -Itests -o $@ $(FUZZ_SCENE_SRC) tests/hw_double.c

clean:
	rm -rf $(BUILD) out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
