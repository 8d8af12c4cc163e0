"""Prints the channels of an LCM log file, one per line with its event count (the test's own
reader of the LCM log format: sync word, event number, time, channel and data lengths)."""
import collections
import struct
import sys

counts = collections.Counter()
with open(sys.argv[1], 'rb') as f:
    while True:
        head = f.read(28)
        if len(head) < 28:
            break
        sync, _, _, clen, dlen = struct.unpack('>IqqII', head)
        if sync != 0xEDA1DA01:
            sys.exit('bad sync word at offset %d' % (f.tell() - 28))
        counts[f.read(clen).decode()] += 1
        f.seek(dlen, 1)
for ch, n in sorted(counts.items()):
    print(ch, n)
