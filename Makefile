# senko -- top-level build.  `make` builds the programs, `make test` runs every
# test, `make demo` renders scenes/fig7d.scn, `make bench` measures.
#
# ---- the architecture ------------------------------------------------------------
# Four libraries, one directory each; a library uses only those named after
# it, so the dependencies run one way (down this table).  Each directory is
# compiled with its own include path, which allows no more (emu/ cannot
# include host/), and tests/check_deps.sh checks the built objects and
# programs (make test runs it; docs/TEAM.md, "The architecture"):
#
#   library     directory   uses                  what
#   libhost.a   host/       link/                 the host's programs: display simulator
#                                                 (sink_*), senko-ref's renderer (ref_*),
#                                                 mesh and OBJ import
#   libemu.a    emu/        link/, firmware/hw.h  the machine: core, CPUs (cpu_*), devices
#                                                 (dev_*), the 68020 image loader
#   liblink.a   link/       --                    both ends of the link: protocol (proto_*),
#                                                 transports (xport_*), picture files (img)
#   libfw.a     firmware/   --                    the renderer: freestanding, integer-only;
#                                                 its whole view of the machine is hw.h
#
# Nothing uses host/; firmware/ uses nothing (hw.h's hw_* are given by emu/'s
# CPU or a test double).  External libraries: liblink (libpng, libfec,
# libusb-1.0), libemu (libunicorn, opened at run time), libhost (SDL2).
#
# Programs (a source file named senko-NAME.c is the main of $(BUILD)/senko-NAME):
#   senko-emu          emu/senko-emu.c   + libemu liblink libfw (the host CPU's firmware)
#   senko-NAME         host/senko-NAME.c + libhost liblink      (senko-host, senko-ref,
#                                        senko-cmp, senko-obj2scn: no firmware, no machine)
#   senko-fw.elf       firmware/*.c + firmware/m68k/, built for the 68020 (no library)
# tests/ may use any library; the fuzz targets (tests/fuzz_*.c) build from sources.
#
# Layout of the build (BUILD, default build/):
#   $(BUILD)/{fw,link,emu,host,tests}/*.o   objects     $(BUILD)/lib{fw,link,emu,host}.a
#   $(BUILD)/senko-*   programs     $(BUILD)/m68k/  the 68020 image's objects
#   $(BUILD)/san/...   the same built with ASan + UBSan; the tests use these
#
# A test tests/test_NAME.c may name the objects it links with a line
#   /* test-objs: fw/fixed fw/core emu/machine */
# (else it links all four libraries) and extra linker flags with
#   /* test-ldflags: -Wl,--wrap=libusb_open */

# `make` alone is `make all` (rules above `all:` -- the 68020 linker script's
# -- must not become the default goal)
.DEFAULT_GOAL := all

BUILD ?= build
CC ?= cc
CLANG ?= clang
OPT ?= -O2

WARN := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
BASE_CFLAGS := -std=c11 $(OPT) -g $(WARN) -MMD -MP
# Each directory's include path: what it may include (the table above).
INC_fw := -Ifirmware
INC_link := -Ilink
INC_emu := -Iemu -Ilink -Ifirmware
INC_host := -Ihost -Ilink
INC_tests := -Itests -Ifirmware -Iemu -Ilink -Ihost
# The firmware is freestanding and integer-only: -mgeneral-regs-only makes any
# floating point a compile error; -fno-builtin and -fno-tree-loop-distribute-
# patterns keep the compiler from calling memset/memcpy behind our back.
# FW_OPT: the firmware is the timed code; -O3 (inlining and unrolling of the
# pass 2 loops) is ~6% fewer instructions on fig7d than -O2 (make bench).
FW_OPT ?= -O3
FW_CFLAGS := $(FW_OPT) -ffreestanding -fno-builtin -mgeneral-regs-only -fno-stack-protector \
	-fno-strict-aliasing -fno-tree-loop-distribute-patterns -fno-common
HOST_CFLAGS := -D_GNU_SOURCE $(shell pkg-config --cflags libpng libusb-1.0 sdl2 unicorn 2>/dev/null)
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# (libunicorn is not linked: the 68020 opens it when it is first built, emu/cpu_m68k.c;
# libfec, Phil Karn's Reed-Solomon codes, is the link's forward error correction)
LIBS := $(shell pkg-config --libs libpng libusb-1.0 sdl2 2>/dev/null || echo -lpng -lusb-1.0 -lSDL2) -lfec -lutil -lpthread -lm -ldl \
	-Wl,--export-dynamic-symbol=page_collection_lock_m68k \
	-Wl,--export-dynamic-symbol=page_collection_unlock_m68k \
	-Wl,--export-dynamic-symbol=tb_invalidate_phys_page_fast_m68k
TEST_LIBS := -lcmocka $(LIBS)
# senko-emu (not its sanitized build) takes libpng, zlib and libfec from their
# static archives (the Debian -dev packages ship them): three shared libraries
# fewer to map and relocate at every start, 1.6% of a fig7d run (farm-bench,
# docs/benchmarks.md).  libc and libm stay shared: the 68020 dlopens Unicorn,
# which a static program cannot.
EMU_STATIC := -lpng16 -lz -lfec
EMU_LIBS_ := -Wl,-Bstatic $(EMU_STATIC) -Wl,-Bdynamic $(filter-out $(EMU_STATIC),$(LIBS))
EMU_LIBS_san/ := $(LIBS)

FW_SRC := $(wildcard firmware/*.c)
LINK_SRC := $(wildcard link/*.c)
EMU_SRC := $(filter-out emu/senko-%.c,$(wildcard emu/*.c))
HOST_SRC := $(filter-out host/senko-%.c,$(wildcard host/*.c))
PROG_SRC := $(wildcard emu/senko-*.c host/senko-*.c)
PROGS := $(patsubst %.c,$(BUILD)/%,$(notdir $(PROG_SRC)))
TEST_SRC := $(wildcard tests/test_*.c)
TESTS := $(patsubst tests/%.c,$(BUILD)/san/%,$(TEST_SRC))

# ---- the 68020 image ----------------------------------------------------------
# The same firmware sources, built for the 68020 (freestanding, soft-float so
# that any floating point fails to link, each function and table in its own
# section so tools/fw_overlays.py can cut the code into overlays), plus the
# board layer (firmware/m68k/: reset vectors, hw.h on the memory-mapped
# devices, memcpy/memset).  FW68_OPT: -Os, the code is memory here.
M68K_CC ?= m68k-linux-gnu-gcc
FW68_OPT ?= -Os -fno-caller-saves
M68K_CFLAGS := -m68020 $(FW68_OPT) -g -std=c11 $(WARN) -ffreestanding -fno-builtin -msoft-float \
	-fno-pic -fno-delete-null-pointer-checks -ffunction-sections -fdata-sections \
	-fno-tree-loop-distribute-patterns -fno-strict-aliasing -fno-common -DFW_SMALL $(INC_fw)
# (fixed128.c's wide products come from firmware/m68k/p128.S instead: the
# same functions by hand, tests/test_p128_m68k.c holds both to __int128)
M68K_OBJS := $(BUILD)/m68k/crt0.o \
	$(patsubst firmware/%.c,$(BUILD)/m68k/%.o,$(filter-out firmware/fixed128.c,$(FW_SRC))) \
	$(BUILD)/m68k/hw68k.o $(BUILD)/m68k/mem68k.o $(BUILD)/m68k/p128.o
$(BUILD)/m68k/%.o: firmware/%.c Makefile
	@mkdir -p $(@D)
	$(M68K_CC) $(M68K_CFLAGS) $(M68K_XFLAGS) -MMD -MP -c $< -o $@
# per file, measured (docs/benchmarks.md, "The 68020 image's words"): the
# parser's and the band's once-called helpers are smaller as calls
$(BUILD)/m68k/scene.o $(BUILD)/m68k/loops.o: M68K_XFLAGS = -fno-inline-functions-called-once
$(BUILD)/m68k/%.o: firmware/m68k/%.c Makefile
	@mkdir -p $(@D)
	$(M68K_CC) $(M68K_CFLAGS) -MMD -MP -c $< -o $@
$(BUILD)/m68k/%.o: firmware/m68k/%.S Makefile
	@mkdir -p $(@D)
	$(M68K_CC) -m68020 -c $< -o $@
$(BUILD)/m68k/senko-fw.ld: $(M68K_OBJS) tools/fw_overlays.py
	python3 tools/fw_overlays.py $@ $(M68K_OBJS)
$(BUILD)/senko-fw.elf: $(BUILD)/m68k/senko-fw.ld $(M68K_OBJS)
	$(M68K_CC) -m68020 -nostdlib -static -Wl,--gc-sections -Wl,--build-id=none \
		-T $(BUILD)/m68k/senko-fw.ld -o $@ $(M68K_OBJS) -lgcc

# A small 68020 image for the CPU binding's unit test (tests/test_cpu68k.c).
$(BUILD)/m68k-tests/cputest.elf: tests/m68k/cputest.S tests/m68k/cputest.ld Makefile
	@mkdir -p $(@D)
	$(M68K_CC) -m68020 -c tests/m68k/cputest.S -o $(@D)/cputest.o
	$(M68K_CC) -m68020 -nostdlib -static -Wl,--build-id=none -T tests/m68k/cputest.ld \
		-o $@ $(@D)/cputest.o
$(BUILD)/san/test_cpu68k: $(BUILD)/m68k-tests/cputest.elf
# Two 68020 images of the wide products for tests/test_p128_m68k.c: the
# assembly the firmware image uses, and fixed128.c built for the 68020.
$(BUILD)/m68k-tests/p128-%.elf: $(BUILD)/m68k-tests/p128drv.o $(BUILD)/m68k/crt0.o \
		$(BUILD)/m68k-tests/p128-%.o tests/m68k/p128test.ld
	$(M68K_CC) -m68020 -nostdlib -static -Wl,--build-id=none -T tests/m68k/p128test.ld -o $@ \
		$(BUILD)/m68k/crt0.o $(BUILD)/m68k-tests/p128drv.o $(BUILD)/m68k-tests/p128-$*.o -lgcc
$(BUILD)/m68k-tests/p128drv.o: tests/m68k/p128drv.c Makefile
	@mkdir -p $(@D)
	$(M68K_CC) $(M68K_CFLAGS) -Wno-missing-prototypes -c $< -o $@
$(BUILD)/m68k-tests/p128-asm.o: firmware/m68k/p128.S Makefile
	@mkdir -p $(@D)
	$(M68K_CC) -m68020 -c $< -o $@
$(BUILD)/m68k-tests/p128-c.o: firmware/fixed128.c Makefile
	@mkdir -p $(@D)
	$(M68K_CC) $(M68K_CFLAGS) -c $< -o $@
$(BUILD)/san/test_p128_m68k: $(BUILD)/m68k-tests/p128-asm.elf $(BUILD)/m68k-tests/p128-c.elf

.PHONY: all progs deps build-deps test demo bench fuzz clean check-firmware check-deps san \
	install uninstall install-udev uninstall-udev
# A plain `make` first checks the Debian packages the build needs (and, as
# root, installs them), so a fresh machine says what is missing instead of
# failing on SDL.h; SENKO_NO_DEPS=1 skips the check.
all: build-deps
	@$(MAKE) --no-print-directory progs
progs: $(PROGS) $(BUILD)/senko-fw.elf

# ---- objects, libraries, programs: normal and sanitized ------------------------
# (every object depends on the Makefile: a change of flags rebuilds it)
define objrules # $(1) = prefix dir under BUILD ("" or "san/" or "pgo/"), $(2) = extra flags,
               # $(3) = the firmware objects' extra flags, $(4) their extra prerequisites
$(BUILD)/$(1)fw/%.o: firmware/%.c Makefile $(4)
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(FW_CFLAGS) $$(INC_fw) $(2) $(3) -c $$< -o $$@
$(BUILD)/$(1)link/%.o: link/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) $$(INC_link) $(2) -c $$< -o $$@
$(BUILD)/$(1)emu/%.o: emu/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) $$(INC_emu) $(2) -c $$< -o $$@
$(BUILD)/$(1)host/%.o: host/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) $$(INC_host) $(2) -c $$< -o $$@
$(BUILD)/$(1)tests/%.o: tests/%.c Makefile
	@mkdir -p $$(@D)
	$$(CC) $$(BASE_CFLAGS) $$(HOST_CFLAGS) $$(INC_tests) -Wno-missing-prototypes $(2) -c $$< -o $$@
$(BUILD)/$(1)libfw.a: $(patsubst firmware/%.c,$(BUILD)/$(1)fw/%.o,$(FW_SRC))
	@rm -f $$@; ar rcs $$@ $$^
$(BUILD)/$(1)liblink.a: $(patsubst link/%.c,$(BUILD)/$(1)link/%.o,$(LINK_SRC))
	@rm -f $$@; ar rcs $$@ $$^
$(BUILD)/$(1)libemu.a: $(patsubst emu/%.c,$(BUILD)/$(1)emu/%.o,$(EMU_SRC))
	@rm -f $$@; ar rcs $$@ $$^
$(BUILD)/$(1)libhost.a: $(patsubst host/%.c,$(BUILD)/$(1)host/%.o,$(HOST_SRC))
	@rm -f $$@; ar rcs $$@ $$^
# senko-emu links only the libraries it uses (--as-needed drops SDL2, which
# only senko-host's window needs), and not Unicorn: the 68020 opens it at
# run time (emu/cpu_m68k.c), so a --cpu host run pays none of its start-up.
# (A static link saved a little more, but a static program cannot dlopen
# the emulator.)  EMU_LDFLAGS adds flags.
$(BUILD)/$(1)senko-emu: $(BUILD)/$(1)emu/senko-emu.o $(BUILD)/$(1)libemu.a $(BUILD)/$(1)liblink.a \
		$(BUILD)/$(1)libfw.a
	$$(CC) $(2) $$(EMU_LDFLAGS) -Wl,--as-needed -o $$@ $$^ $$(EMU_LIBS_$(1))
$(BUILD)/$(1)senko-%: $(BUILD)/$(1)host/senko-%.o $(BUILD)/$(1)libhost.a $(BUILD)/$(1)liblink.a
	$$(CC) $(2) -o $$@ $$^ $$(LIBS)
endef
EMU_LDFLAGS ?=
# ---- the host firmware, guided by its profile (PGO=1, the default) -------------
# The normal build's firmware objects -- the code senko-emu --cpu host times --
# are compiled with gcc's profile feedback: an instrumented senko-emu
# (BUILD/pgo/, -fprofile-generate) renders the training set below, and its
# counts (BUILD/pgo/fw/*.gcda, found through -dumpbase) guide the optimiser's
# block layout, inlining and hot/cold split.  The maths and the pictures are
# the same (make test, the picture gate); the training set leaves out the
# bench's scenes (fig7d, the dense grids of 256), and -fprofile-partial-training
# optimises what it did not run as without a profile.  Measured:
# docs/benchmarks.md, "The host firmware, guided by its profile".  PGO=0
# builds without (no instrumented build, no training); the default is 1 with
# gcc, 0 with another compiler.  (Set here, before the rules that name it.)
PGO ?= $(if $(filter 0,$(shell $(CC) -v 2>&1 | grep -c 'gcc version')),0,1)
ifeq ($(PGO),1)
PGO_STAMP := $(BUILD)/pgo/trained
# (-Wno-maybe-uninitialized: with the profile gcc 12 takes shade_span's tol,
# always written by shade_tol before it is read, for maybe unset)
FW_PGO = -fprofile-use -fprofile-partial-training -Wno-missing-profile -Wno-maybe-uninitialized \
	-dumpbase $(BUILD)/pgo/fw/$*
endif
$(eval $(call objrules,,,$$(FW_PGO),$$(PGO_STAMP)))
$(eval $(call objrules,san/,$(SAN_FLAGS)))
# (only the firmware is instrumented: its counts are the ones used)
$(eval $(call objrules,pgo/,,-fprofile-generate))
EMU_LIBS_pgo/ := $(EMU_LIBS_) -lgcov

PGO_RUN = $(BUILD)/pgo/senko-emu --cpu host
$(BUILD)/pgo/trained: $(BUILD)/pgo/senko-emu tools/mkscenes.py
	@find $(BUILD)/pgo -name '*.gcda' -exec rm -f {} +
	@python3 tools/mkscenes.py dense 64 $(BUILD)/pgo/dense64.scn >/dev/null
	@python3 tools/mkscenes.py grid 64 $(BUILD)/pgo/grid64.scn >/dev/null
	@printf '1 1 0.75 0 0 1\n2 1.5 0 0 0 1\n' > $(BUILD)/pgo/probe.txt
	@echo "pgo: the instrumented senko-emu renders the training set"
	$(PGO_RUN) scenes/fig7a.scn -o $(BUILD)/pgo/t.ppm
	$(PGO_RUN) scenes/fig7c.scn --per-pixel -o $(BUILD)/pgo/t.ppm
	$(PGO_RUN) scenes/fig7e.scn --shading paper -o $(BUILD)/pgo/t.ppm
	$(PGO_RUN) scenes/office30.scn -o $(BUILD)/pgo/t.ppm
	$(PGO_RUN) $(BUILD)/pgo/dense64.scn -o $(BUILD)/pgo/t.ppm
	$(PGO_RUN) $(BUILD)/pgo/grid64.scn --view falsecolor -o $(BUILD)/pgo/t.ppm
	$(PGO_RUN) scenes/fig7b.scn --probe $(BUILD)/pgo/probe.txt >/dev/null
	@touch $@

san: $(patsubst %.c,$(BUILD)/san/%,$(notdir $(PROG_SRC)))

# ---- tests -------------------------------------------------------------------
# Objects a test names in its test-objs line, else the four libraries.
test_objs = $(or $(foreach o,$(shell sed -n 's|^/\* *test-objs: *\(.*\)\*/.*|\1|p' $(1)),$(BUILD)/san/$(o).o),\
	$(BUILD)/san/libemu.a $(BUILD)/san/libhost.a $(BUILD)/san/liblink.a $(BUILD)/san/libfw.a)
test_ldflags = $(shell sed -n 's|^/\* *test-ldflags: *\(.*\)\*/.*|\1|p' $(1))
define testrule
$(BUILD)/san/$(1): $(BUILD)/san/tests/$(1).o $(call test_objs,tests/$(1).c)
	$$(CC) $(SAN_FLAGS) -o $$@ $$(filter %.o %.a,$$^) $(call test_ldflags,tests/$(1).c) $$(TEST_LIBS)
endef
$(foreach t,$(TEST_SRC),$(eval $(call testrule,$(basename $(notdir $(t))))))

deps:
	@sh tools/deps.sh
build-deps:
	@[ "$(SENKO_NO_DEPS)" = 1 ] || sh tools/deps.sh build

test: deps
	@$(MAKE) --no-print-directory progs san $(TESTS)
	@BUILD=$(BUILD) sh tests/run.sh

check-firmware: $(BUILD)/libfw.a
	@sh tests/check_firmware.sh $(BUILD)

check-deps: progs
	@sh tests/check_deps.sh $(BUILD)

demo: deps
	@$(MAKE) --no-print-directory progs
	@mkdir -p out
	@sh tools/demo.sh $(BUILD)

bench: deps
	@$(MAKE) --no-print-directory progs
	@sh tools/bench.sh $(BUILD)

fuzz: deps
	@$(MAKE) --no-print-directory $(FUZZ_TARGETS)
	@sh tools/fuzz.sh $(BUILD)

# libFuzzer targets (clang): the host's link decoder (tests/fuzz_proto.c) and
# the firmware's scene reader on the hw.h double (tests/fuzz_scene.c)
FUZZ_TARGETS := $(BUILD)/fuzz-proto $(BUILD)/fuzz-scene
FUZZ_FLAGS := -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=fuzzer,address,undefined \
	-fno-sanitize-recover=undefined
FUZZ_PROTO_SRC := tests/fuzz_proto.c link/proto_frame.c link/proto_msg.c \
	link/proto_line.c link/proto_rx.c link/proto_tx.c
FUZZ_SCENE_SRC := tests/fuzz_scene.c firmware/scene.c firmware/lex.c \
	firmware/core.c firmware/io.c firmware/fixed.c
# (the CRC, a table loop without decisions, is built without coverage hooks:
# they were a third of the target's time)
$(BUILD)/fuzz-proto_crc.o: link/proto_crc.c link/proto.h Makefile
	@mkdir -p $(@D)
	$(CLANG) -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=address,undefined -fno-sanitize-recover=undefined \
		$(INC_link) -c -o $@ $<
$(BUILD)/fuzz-proto: $(FUZZ_PROTO_SRC) $(BUILD)/fuzz-proto_crc.o link/proto.h Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) $(INC_link) -o $@ $(FUZZ_PROTO_SRC) $(BUILD)/fuzz-proto_crc.o -lfec -lpthread
# (the hw.h double and the display device it carries are the harness, not
# the target: sanitized, but without coverage hooks, so that filling a fresh
# 48 kW core costs microseconds)
FUZZ_HARNESS := $(BUILD)/fuzz-hw_double.o $(BUILD)/fuzz-dev_display.o
FUZZ_HARNESS_CC = $(CLANG) -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=address,undefined \
	-fno-sanitize-recover=undefined $(INC_tests) -c -o $@ $<
$(BUILD)/fuzz-hw_double.o: tests/hw_double.c tests/hw_double.h firmware/hw.h Makefile
	@mkdir -p $(@D)
	$(FUZZ_HARNESS_CC)
$(BUILD)/fuzz-dev_display.o: emu/dev_display.c emu/dev_display.h emu/machine.h Makefile
	@mkdir -p $(@D)
	$(FUZZ_HARNESS_CC)
$(BUILD)/fuzz-scene: $(FUZZ_SCENE_SRC) $(FUZZ_HARNESS) $(wildcard firmware/*.h) Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_FLAGS) $(INC_tests) -o $@ $(FUZZ_SCENE_SRC) $(FUZZ_HARNESS)
# the same targets with source-based coverage (FUZZ_COVERAGE=1 sh tools/fuzz.sh: line
# coverage of the corpus with llvm-cov)
FUZZ_COV_FLAGS := -std=c11 -O1 -g -D_GNU_SOURCE -fsanitize=fuzzer -fprofile-instr-generate \
	-fcoverage-mapping
$(BUILD)/fuzz-proto-cov: $(FUZZ_PROTO_SRC) link/proto.h Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_COV_FLAGS) $(INC_link) -o $@ $(FUZZ_PROTO_SRC) link/proto_crc.c -lfec -lpthread
$(BUILD)/fuzz-scene-cov: $(FUZZ_SCENE_SRC) tests/hw_double.c emu/dev_display.c $(wildcard firmware/*.h) Makefile
	@mkdir -p $(@D)
	$(CLANG) $(FUZZ_COV_FLAGS) $(INC_tests) -o $@ $(FUZZ_SCENE_SRC) tests/hw_double.c emu/dev_display.c

# ---- install -------------------------------------------------------------------
# make install [PREFIX=/usr/local] [DESTDIR=staging]: the programs, the
# 68020 image where senko-emu looks for it ($(PREFIX)/lib/senko), the man
# pages.  make install-udev: docs/usb.md's udev rule (tools/70-senko.rules)
# under $(PREFIX)/lib/udev/rules.d -- udev reads /usr/lib/udev/rules.d, so
# use PREFIX=/usr there (or copy the rule to /etc/udev/rules.d).
PREFIX ?= /usr/local
DESTDIR ?=
BINDIR := $(PREFIX)/bin
FWDIR := $(PREFIX)/lib/senko
MAN1DIR := $(PREFIX)/share/man/man1
MAN5DIR := $(PREFIX)/share/man/man5
UDEVDIR := $(PREFIX)/lib/udev/rules.d
MAN1 := docs/man/senko-emu.1 docs/man/senko-host.1 docs/man/senko-obj2scn.1
MAN5 := docs/man/senko-scene.5
FW_IMAGE := $(BUILD)/senko-fw.elf

install: all
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MAN1DIR) $(DESTDIR)$(MAN5DIR)
	install -m 755 $(PROGS) $(DESTDIR)$(BINDIR)/
	install -m 644 $(MAN1) $(DESTDIR)$(MAN1DIR)/
	install -m 644 $(MAN5) $(DESTDIR)$(MAN5DIR)/
	install -d $(DESTDIR)$(FWDIR)
	install -m 644 $(FW_IMAGE) $(DESTDIR)$(FWDIR)/

uninstall:
	rm -f $(addprefix $(DESTDIR)$(BINDIR)/,$(notdir $(PROGS)))
	rm -f $(addprefix $(DESTDIR)$(MAN1DIR)/,$(notdir $(MAN1)))
	rm -f $(addprefix $(DESTDIR)$(MAN5DIR)/,$(notdir $(MAN5)))
	rm -f $(DESTDIR)$(FWDIR)/senko-fw.elf
	-rmdir $(DESTDIR)$(FWDIR) 2>/dev/null
	rm -f $(DESTDIR)$(UDEVDIR)/70-senko.rules

install-udev:
	install -d $(DESTDIR)$(UDEVDIR)
	install -m 644 tools/70-senko.rules $(DESTDIR)$(UDEVDIR)/70-senko.rules
	@echo "install-udev: now run: udevadm control --reload-rules && udevadm trigger (and replug)"

uninstall-udev:
	rm -f $(DESTDIR)$(UDEVDIR)/70-senko.rules

clean:
	rm -rf $(BUILD) out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
