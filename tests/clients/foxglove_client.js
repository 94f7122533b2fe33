#!/usr/bin/env node
// A live-view client built on Foxglove's published client library, @foxglove/ws-protocol's
// FoxgloveClient (tests/test_live.py runs it; install with `npm ci --prefix tests/clients`).
//
//   node foxglove_client.js URL TOPICS [SUBPROTOCOL] [TIMEOUT_S]
//
// Connects to URL offering only SUBPROTOCOL (default: the library's own
// FoxgloveClient.SUPPORTED_SUBPROTOCOL), retrying while the connection is refused (the server
// is still starting), subscribes to each of the comma-separated TOPICS once advertised, and
// keeps the first message of each. Then prints one JSON line on stdout and exits 0:
//   {library, subprotocol (negotiated), offered, serverInfo, errors (protocol errors the
//    library reported), topics: {topic: {schemaName, encoding, schemaEncoding, schema, data}}}
// with schema and data in base64. Exits 1 when the server refuses the connection or closes it
// first, 2 after TIMEOUT_S (default 60) seconds; the reason goes to stderr.
"use strict";

const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const library = require("@foxglove/ws-protocol/package.json").version;

const [url, topicList, offeredArg, timeoutArg] = process.argv.slice(2);
if (!url || !topicList) {
  process.stderr.write("usage: node foxglove_client.js URL TOPICS [SUBPROTOCOL] [TIMEOUT_S]\n");
  process.exit(64);
}
const wanted = new Set(topicList.split(","));
const offered = offeredArg || FoxgloveClient.SUPPORTED_SUBPROTOCOL;
const timeoutMs = 1000 * Number(timeoutArg || 60);
const RETRY_MS = 200;

const report = { library, offered, subprotocol: null, serverInfo: null, errors: [], topics: {} };

function fail(code, why) {
  process.stderr.write(`foxglove_client: ${why}\n`);
  process.exit(code);
}

const timer = setTimeout(() => {
  const missing = [...wanted].filter((t) => !(t in report.topics));
  fail(2, `timed out after ${timeoutMs / 1000} s; missing ${missing.join(", ")}`);
}, timeoutMs);

function done(client) {
  clearTimeout(timer);
  process.stdout.write(JSON.stringify(report) + "\n", () => {
    client.close();
    process.exit(0);
  });
}

function connect() {
  const ws = new WebSocket(url, [offered]);
  const client = new FoxgloveClient({ ws });
  const channels = new Map(); // subscription id -> channel
  let opened = false;
  let lastError = null;
  client.on("open", () => {
    opened = true;
    report.subprotocol = ws.protocol;
  });
  client.on("error", (error) => {
    lastError = error;
    if (opened) report.errors.push(String(error && error.message));
  });
  client.on("serverInfo", (info) => {
    report.serverInfo = { name: info.name, capabilities: info.capabilities };
  });
  client.on("advertise", (advertised) => {
    for (const channel of advertised) {
      if (wanted.has(channel.topic)) channels.set(client.subscribe(channel.id), channel);
    }
  });
  client.on("message", ({ subscriptionId, data }) => {
    const channel = channels.get(subscriptionId);
    if (!channel || channel.topic in report.topics) return;
    report.topics[channel.topic] = {
      schemaName: channel.schemaName,
      encoding: channel.encoding,
      schemaEncoding: channel.schemaEncoding,
      schema: channel.schema,
      data: Buffer.from(data.buffer, data.byteOffset, data.byteLength).toString("base64"),
    };
    if (Object.keys(report.topics).length === wanted.size) done(client);
  });
  client.on("close", (event) => {
    const refused = lastError && lastError.code === "ECONNREFUSED";
    if (!opened && refused) {
      setTimeout(connect, RETRY_MS);
    } else if (!opened) {
      fail(1, `connection refused offering ${offered}: ${lastError && lastError.message}`);
    } else {
      fail(1, `server closed the connection (code ${event && event.code}) first`);
    }
  });
}

connect();
