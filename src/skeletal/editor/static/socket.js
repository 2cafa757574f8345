// The WebSocket to the engine: JSON requests out, JSON state and binary pictures in.
// Binary messages: uint32 header length, JSON header, float32 coordinates.

const utf8 = new TextDecoder();

export function decode(buffer) {
  const view = new DataView(buffer);
  const length = view.getUint32(0, true);
  const header = JSON.parse(utf8.decode(new Uint8Array(buffer, 4, length)));
  const coords = new Float32Array(buffer, 4 + length);
  return { header, coords };
}

export class Socket {
  constructor(handlers) {
    this.handlers = handlers;
    this.pending = new Map(); // channel -> latest request waiting for its turn
    this.busy = new Set();    // channels with a request in flight
    this.seq = 0;
    this.connect();
  }

  connect() {
    const ws = new WebSocket(`ws://${location.host}/ws`);
    ws.binaryType = "arraybuffer";
    ws.onmessage = (event) => this.receive(event.data);
    ws.onclose = () => this.handlers.closed?.();
    ws.onopen = () => this.handlers.opened?.();
    this.ws = ws;
  }

  send(message) {
    if (this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(message));
  }

  // Latest wins: while a request of this channel is in flight, later ones
  // replace each other and only the last is sent when the answer comes.
  request(channel, message) {
    message.seq = ++this.seq;
    message.channel = channel;
    if (this.busy.has(channel)) {
      this.pending.set(channel, message);
      return;
    }
    this.busy.add(channel);
    this.send(message);
  }

  cancel(channel) {
    this.pending.delete(channel);
    this.busy.delete(channel);
  }

  settle(channel) {
    const next = this.pending.get(channel);
    if (next) {
      this.pending.delete(channel);
      this.send(next);
    } else {
      this.busy.delete(channel);
    }
  }

  receive(data) {
    if (typeof data === "string") {
      const message = JSON.parse(data);
      if (message.type === "error" && message.channel) this.settle(message.channel);
      this.handlers[message.type]?.(message);
      return;
    }
    const { header, coords } = decode(data);
    if (header.channel) this.settle(header.channel);
    this.handlers[header.type]?.(header, coords);
  }
}
