# The two commands a fresh Debian 12 machine needs: `make demo` and `make test`.
# Each installs what is missing (scripts/bootstrap.sh), configures, builds and runs.
.PHONY: demo test fuzz bench models format format-check bootstrap clean

demo:
	scripts/demo.sh

test:
	scripts/test.sh

fuzz:
	scripts/bootstrap.sh
	scripts/fuzz.sh $${FUZZ_SECONDS:-600}

bench:
	scripts/bench.sh

models:
	scripts/bootstrap.sh --models
	scripts/models.sh

format:
	git ls-files '*.cpp' '*.hpp' '*.h' '*.cc' | xargs clang-format -i

format-check:
	git ls-files '*.cpp' '*.hpp' '*.h' '*.cc' | xargs clang-format --dry-run --Werror

bootstrap:
	scripts/bootstrap.sh

clean:
	rm -rf build
