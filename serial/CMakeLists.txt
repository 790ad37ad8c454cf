# One binary format for checkpoints, replicas.bin and shards: little-endian fields, CRC-32.
roughgas_module(serial Boost::boost)
