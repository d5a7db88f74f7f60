# doblab — the two commands: `make demo` and `make test`.
BUILD ?= build
DEPS_STAMP := $(BUILD)/.deps-ok

.PHONY: all deps build demo test test-docker-source test-full bench clean

all: build

$(DEPS_STAMP): scripts/install-deps.sh
	bash scripts/install-deps.sh
	mkdir -p $(BUILD) && touch $@

deps: $(DEPS_STAMP)

build: deps
	cmake --preset release
	cmake --build --preset release

demo: build
	./$(BUILD)/doblab demo

# Every test: ctest (unit, multi-process, browser), the ASan+UBSan+libFuzzer leg, and the
# three-container test on an image around this build's install tree.
test: build
	ctest --preset release --output-on-failure
	bash scripts/sanitize-test.sh
	BUILD=$(BUILD) bash scripts/docker-test.sh

# The image built from source (docker/Dockerfile, what `docker-compose build` does): the same
# three-container test, plus about 4 min of compiling inside the image. .ci/run runs it too.
test-docker-source: build
	BUILD=$(BUILD) bash scripts/docker-test.sh --from-source

test-full: test test-docker-source

bench: build
	./$(BUILD)/doblab bench

clean:
	rm -rf $(BUILD)
