// Reads an MCAP file with the official TypeScript reader (@mcap/core, with
// @mcap/support's zstd) and prints what it found as one JSON line: the
// channels with their schemas, the message count per topic, the time range
// and the first message of each topic. Protobuf channels (/ticks) are
// decoded with protobufjs from the schema's FileDescriptorSet, and their
// series rebuilt from the channel's "layout" metadata (quantum, delta order):
// the ticks they hold and the first block's right force, tick by tick.
// Usage: node check_mcap.cjs NPM_DIR FILE
"use strict";
const { createRequire } = require("node:module");
const fs = require("node:fs/promises");

async function main() {
  const [npmDir, file] = process.argv.slice(2);
  const req = createRequire(npmDir.replace(/\/?$/, "/") + "node_modules/");
  const { McapIndexedReader, McapStreamReader } = req("@mcap/core");
  const { loadDecompressHandlers } = req("@mcap/support");
  const decompressHandlers = await loadDecompressHandlers();
  const protobuf = req("protobufjs");
  const descriptor = req("protobufjs/ext/descriptor");
  const types = new Map();  // schema id -> protobufjs type
  const handle = await fs.open(file, "r");
  const size = BigInt((await handle.stat()).size);
  const readable = {
    size: async () => size,
    read: async (offset, length) => {
      const buf = Buffer.alloc(Number(length));
      await handle.read(buf, 0, Number(length), Number(offset));
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
    },
  };
  // The indexed reader: the summary, its chunk and message indexes.
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const out = { channels: {}, counts: {}, first: {}, start_ns: null, end_ns: null, chunks: reader.chunkIndexes.length,
                statistics: null, metadata: [] };
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    const parses = () => {
      try {
        if (schema.encoding === "protobuf") {
          const root = protobuf.Root.fromDescriptor(descriptor.FileDescriptorSet.decode(schema.data));
          types.set(ch.schemaId, root.lookupType(schema.name));
        } else {
          JSON.parse(new TextDecoder().decode(schema.data));
        }
        return true;
      } catch {
        return false;
      }
    };
    out.channels[ch.topic] = { id, message_encoding: ch.messageEncoding, schema_name: schema ? schema.name : null,
                               schema_encoding: schema ? schema.encoding : null, schema_parses: schema ? parses() : false,
                               metadata: Object.fromEntries(ch.metadata) };
    out.counts[ch.topic] = 0;
  }
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const topic = reader.channelsById.get(m.channelId).topic;
    out.counts[topic] += 1;
    const ch = reader.channelsById.get(m.channelId);
    if (ch.messageEncoding === "protobuf") {
      const block = types.get(ch.schemaId).toObject(types.get(ch.schemaId).decode(m.data), { longs: Number, defaults: true });
      out.ticks = (out.ticks || 0) + block.ticks;
      if (!(topic in out.first)) {
        // right.force: 3 components after each other, each delta-coded.
        const layout = JSON.parse(ch.metadata.get("layout"))["right.force"];
        const counts = block.right.force, n = block.ticks, force = [];
        for (let k = 0; k < 3; ++k) {
          let c = counts.slice(k * n, (k + 1) * n);
          for (let o = 0; o < layout.delta_order; ++o) for (let t = 1; t < n; ++t) c[t] += c[t - 1];
          c.forEach((v, t) => { (force[t] = force[t] || [])[k] = v * layout.quantum; });
        }
        out.first[topic] = { first_tick: block.first_tick, ticks: block.ticks, right_force: force };
      }
    } else if (!(topic in out.first)) {
      out.first[topic] = JSON.parse(new TextDecoder().decode(m.data));
    }
    if (out.start_ns === null || m.logTime < BigInt(out.start_ns)) out.start_ns = m.logTime.toString();
    if (out.end_ns === null || m.logTime > BigInt(out.end_ns)) out.end_ns = m.logTime.toString();
  }
  if (reader.statistics) {
    out.statistics = { message_count: reader.statistics.messageCount.toString(),
                       channel_count: reader.statistics.channelCount, chunk_count: reader.statistics.chunkCount };
  }
  for (const [name] of reader.metadataIndexes.map((i) => [i.name])) out.metadata.push(name);
  // The stream reader: every record in order, CRCs checked.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(new Uint8Array(await fs.readFile(file)));
  let records = 0;
  for (let r; (r = stream.nextRecord()); ) records += 1;
  out.stream_records = records;
  out.stream_done = stream.done();
  await handle.close();
  process.stdout.write(JSON.stringify(out) + "\n");
}

main().catch((e) => {
  process.stderr.write("check_mcap: " + (e && e.stack ? e.stack : e) + "\n");
  process.exit(1);
});
