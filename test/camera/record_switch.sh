#!/bin/sh
# A --switch command for the tests: `record_switch.sh FILE SIDE` appends SIDE (left or right) to
# FILE, so that a test reads back which camera was switched to, in order.
printf '%s\n' "$2" >> "$1"
