# doblab — the two commands: `make demo` and `make test`.
BUILD ?= build
DEPS_STAMP := $(BUILD)/.deps-ok

.PHONY: all deps build demo test bench clean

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

test: build
	ctest --preset release --output-on-failure
	bash scripts/sanitize-test.sh
	BUILD=$(BUILD) bash scripts/docker-test.sh

bench: build
	./$(BUILD)/doblab bench

clean:
	rm -rf $(BUILD)
