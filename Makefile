# spintol: make | make test | make test-asan | make test-tsan | make mpi | make test-mpi | make examples |
# make bench | make install
CC      ?= cc
PREFIX  ?= /usr/local
BUILD   ?= build
# -O3: its vectorizer takes the elementwise loops (axpy-like column updates) that -O2's
# very cheap cost model leaves scalar; without -ffast-math no sum is reassociated, so the
# results are the same bits (every example's Monte-Carlo CSV compared), about 10 % fewer
# instructions (bench once 128, mc-sample).
OPT     ?= -O3 -g
WARN     = -Wall -Wextra -Wpedantic -Wvla -Werror
CFLAGS  += -std=c11 $(OPT) $(WARN) -fPIC -fopenmp -Iinclude -I. -D_POSIX_C_SOURCE=200809L
LIBS     = -llapacke -llapack -lblas -lyaml -lm -fopenmp
# The commands (build/spintol, build/spintol-mpi) take LAPACKE, LAPACK, BLAS and libyaml
# from their static archives: resolving the shared ones' symbols was 3.5 M of the 4.5 M
# instructions of `spintol check` (see make bench).  Reference LAPACK is Fortran, so the
# Fortran runtime (libgfortran, whose dev link comes with Debian's gfortran) stays shared
# with libc, libm and the OpenMP runtime: a fully static binary crashed at exit in
# libgfortran.  libspintol.so and the suites link the shared libraries (LIBS).
CLI_LIBS = -Wl,-Bstatic -llapacke -llapack -lblas -lyaml -Wl,-Bdynamic -lgfortran -lm -fopenmp
CHECK_LIBS := $(shell pkg-config --libs check 2>/dev/null || echo -lcheck -lsubunit -lrt -lpthread -lm)

# The library's stages, bottom up (docs/architecture.md); make check-layout keeps the
# include rules between them.
STAGES   = base model mech solve stats io
LIB_SRC  = $(foreach s,$(STAGES),$(wildcard src/$(s)/*.c))
CLI_SRC  = $(wildcard src/cli/*.c)
TEST_SRC = $(wildcard tests/*.c)
EX_SRC   = $(wildcard examples/*.c)
BENCH_SRC = $(wildcard bench/*.c)

LIB_OBJ  = $(LIB_SRC:%.c=$(BUILD)/%.o)
CLI_OBJ  = $(CLI_SRC:%.c=$(BUILD)/%.o)
TEST_OBJ = $(TEST_SRC:%.c=$(BUILD)/%.o)
HEADERS  = $(wildcard include/*.h ad/*.h src/*/*.h)

.PHONY: all deps test test-asan test-tsan test-install check-layout check-exports examples bench install clean figures \
	mpi test-mpi
all: $(BUILD)/libspintol.a $(BUILD)/libspintol.so $(BUILD)/spintol

# Debian packages the build, the tests and the figures need (run as root, or with sudo).
DEB_PACKAGES = build-essential pkg-config check liblapacke-dev liblapack-dev libblas-dev \
	gfortran libyaml-dev gnuplot-nox valgrind clang libomp-dev openmpi-bin libopenmpi-dev
deps:
	@if dpkg -s $(DEB_PACKAGES) >/dev/null 2>&1; then echo "deps: all installed"; else \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $(DEB_PACKAGES); fi

$(BUILD)/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/libspintol.a: $(LIB_OBJ)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/libspintol.so: $(LIB_OBJ) src/spintol.map
	$(CC) -shared -Wl,--version-script=src/spintol.map -Wl,-soname,libspintol.so -o $@ $(LIB_OBJ) $(LIBS)

$(BUILD)/spintol: $(CLI_OBJ) $(BUILD)/libspintol.a
	$(CC) $(CFLAGS) -o $@ $(CLI_OBJ) $(BUILD)/libspintol.a $(CLI_LIBS)

# The suites also depend on the test headers (fixtures, helpers).
$(TEST_OBJ): $(wildcard tests/*.h)

# (and the command's number formatter, src/cli/number.c, which the cli suite checks
# against printf)
$(BUILD)/check_spintol: $(TEST_OBJ) $(BUILD)/src/cli/number.o $(BUILD)/libspintol.a
	$(CC) $(CFLAGS) -o $@ $(TEST_OBJ) $(BUILD)/src/cli/number.o $(BUILD)/libspintol.a $(LIBS) \
	$(CHECK_LIBS)

# The tests run from the project root (they read examples/ and tests/data/).  The mpi
# suite compares build/spintol-mpi with build/spintol when it has been built (make mpi):
# then it is kept up to date here too.
test: $(BUILD)/check_spintol $(BUILD)/spintol $(if $(wildcard $(BUILD)/spintol-mpi),$(BUILD)/spintol-mpi)
	SPINTOL=$(BUILD)/spintol SPINTOL_MPI=$(BUILD)/spintol-mpi MPIRUN="$(MPIRUN)" $(BUILD)/check_spintol

# The command over MPI ranks (OpenMPI from Debian: make deps): the same command line as
# build/spintol, the CLI compiled by mpicc with -DSPINTOL_MPI (src/cli/parallel.c holds
# every MPI call) against the same libspintol.a, which knows nothing of MPI; the default
# build and build/spintol do not depend on MPI.
MPICC  ?= mpicc
MPI_OBJ = $(CLI_SRC:%.c=$(BUILD)/mpi/%.o)
# mpirun for the tests: --oversubscribe (more ranks than cores), --allow-run-as-root (CI
# containers run as root), and no single-copy (CMA) transfers in the shared-memory
# transport, which need ptrace rights a container may not give.
MPIRUN ?= mpirun --oversubscribe --allow-run-as-root --mca btl_vader_single_copy_mechanism none
mpi:
	@command -v $(MPICC) >/dev/null 2>&1 || { echo "make mpi: no $(MPICC) (Debian: make deps, or apt-get install openmpi-bin libopenmpi-dev)"; exit 1; }
	$(MAKE) $(BUILD)/spintol-mpi
$(BUILD)/mpi/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(MPICC) $(CFLAGS) -DSPINTOL_MPI -c $< -o $@
$(BUILD)/spintol-mpi: $(MPI_OBJ) $(BUILD)/libspintol.a
	$(MPICC) $(CFLAGS) -o $@ $(MPI_OBJ) $(BUILD)/libspintol.a $(CLI_LIBS)
# The sweep's CSV under mpirun -np 1, 2, 3 is byte-identical to build/spintol's
# (tests/check_mpi.c).
test-mpi: mpi $(BUILD)/check_spintol $(BUILD)/spintol
	CK_RUN_SUITE=mpi SPINTOL=$(BUILD)/spintol SPINTOL_MPI=$(BUILD)/spintol-mpi MPIRUN="$(MPIRUN)" \
	$(BUILD)/check_spintol

# The same suite under AddressSanitizer and UndefinedBehaviorSanitizer.
test-asan:
	$(MAKE) BUILD=build/asan OPT="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" \
	LDFLAGS="-fsanitize=address,undefined" test

# The same suite under ThreadSanitizer.  gcc's libgomp is not instrumented: TSan cannot
# see its barriers and reports races that are not there.  So this build is clang's, with
# LLVM's libomp and its Archer tool (libarcher.so, Debian's libomp-dev), which tells TSan
# about OpenMP's synchronization; TSan ignores the libraries that are not instrumented
# (libomp itself, LAPACK, libyaml, Check), and the first report fails the test.
TSAN_CC ?= clang
ARCHER  ?= $(firstword $(wildcard $(shell $(TSAN_CC) -print-resource-dir 2>/dev/null)/../../libarcher.so) \
	$(wildcard /usr/lib/llvm-*/lib/libarcher.so))
test-tsan:
	@test -f "$(ARCHER)" || { echo "test-tsan: no libarcher.so for $(TSAN_CC) (Debian: libomp-dev)"; exit 1; }
	OMP_TOOL_LIBRARIES="$(ARCHER)" TSAN_OPTIONS="ignore_noninstrumented_modules=1 halt_on_error=1 $(TSAN_OPTIONS)" \
	$(MAKE) CC=$(TSAN_CC) BUILD=build/tsan OPT="-O1 -g -fsanitize=thread -fno-omit-frame-pointer" test

# The include rules between the stages, and the symbols the libraries define.
check-layout:
	tests/layout/check-layout.sh
check-exports: $(BUILD)/libspintol.a $(BUILD)/libspintol.so
	tests/layout/check-exports.sh $(BUILD)

examples: $(EX_SRC:examples/%.c=$(BUILD)/examples/%)
$(BUILD)/examples/%: examples/%.c $(BUILD)/libspintol.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -o $@ $< $(BUILD)/libspintol.a $(LIBS)

bench: $(BUILD)/bench_spintol $(BUILD)/spintol
	bench/run $(BUILD)
# bench/ builds its models from the tests' fixture catalogue (no Check needed).
BENCH_FIXTURES = tests/fixtures.c tests/fixtures.h
$(BUILD)/bench_spintol: $(BENCH_SRC) $(BENCH_FIXTURES) $(BUILD)/libspintol.a $(HEADERS)
	$(CC) $(CFLAGS) -Isrc -o $@ $(BENCH_SRC) tests/fixtures.c $(BUILD)/libspintol.a $(LIBS)

# The paper's figures and CPU-time tables, redrawn from this build (gnuplot).
figures: all
	docs/figures/make-figures.sh $(BUILD)

install: all
	install -d $(DESTDIR)$(PREFIX)/include $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/bin
	install -m 644 include/spintol.h include/spintol_io.h $(DESTDIR)$(PREFIX)/include/
	install -m 644 $(BUILD)/libspintol.a $(BUILD)/libspintol.so $(DESTDIR)$(PREFIX)/lib/
	install -m 755 $(BUILD)/spintol $(DESTDIR)$(PREFIX)/bin/
	sed -e 's|@PREFIX@|$(PREFIX)|' spintol.pc.in > $(DESTDIR)$(PREFIX)/lib/pkgconfig/spintol.pc

# Install into a scratch prefix and build an example against it as a user would: with the
# shared library (found at run time through an rpath) and fully static from
# pkg-config --static; both must run.
test-install: all
	@d=$$(mktemp -d) && $(MAKE) -s install PREFIX=$$d >/dev/null && \
	export PKG_CONFIG_PATH=$$d/lib/pkgconfig && \
	$(CC) -std=c11 examples/simple_pendulum.c -o $$d/shared $$(pkg-config --cflags --libs spintol) \
	  -Wl,-rpath,$$d/lib && $$d/shared >/dev/null && \
	$(CC) -std=c11 examples/simple_pendulum.c -o $$d/static -static \
	  $$(pkg-config --cflags --static --libs spintol) && $$d/static >/dev/null && \
	echo "install: examples/simple_pendulum.c built and run against the shared (rpath) and the static library"; \
	rc=$$?; rm -rf $$d; exit $$rc

clean:
	rm -rf $(BUILD)
