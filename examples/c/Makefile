# Build the C servo loop around an exported coupling.
#   fuzzycoupling export c SCENARIO --out build/fc   (or: make SCENARIO=my.toml export)
#   make                                             -> ./servo_udp
SCENARIO ?= reproduce_exp1_adaptive
EXPORT ?= build/fc
CC ?= cc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic -ffp-contract=off

servo_udp: servo_udp.c $(EXPORT)/fc.c $(EXPORT)/fc.h
	$(CC) $(CFLAGS) -I$(EXPORT) servo_udp.c $(EXPORT)/fc.c -lm -o $@

$(EXPORT)/fc.c $(EXPORT)/fc.h:
	fuzzycoupling export c $(SCENARIO) --out $(EXPORT)

export:
	fuzzycoupling export c $(SCENARIO) --out $(EXPORT)

clean:
	rm -rf servo_udp build

.PHONY: export clean
