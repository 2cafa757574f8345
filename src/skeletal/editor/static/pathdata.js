// SVG path data of float32 rings, numbers with at most two decimals.
//
// num() and ringData() state the format; ringsData() writes the same text as
// ASCII bytes into one reused buffer and decodes it once, which for a live
// preview's ~6,000 vertices is about twice as fast as concatenating strings.

// v with at most two decimals, as String(Math.round(v * 100) / 100) writes it, from
// integers (printing them is several times faster than printing fractions).
export function num(v) {
  return hundredths(Math.round(v * 100));
}

// The integer k / 100 as num() prints it.
function hundredths(k) {
  if (!Number.isSafeInteger(k)) return String(k / 100);
  let sign = "";
  if (k < 0) { sign = "-"; k = -k; }
  const whole = Math.floor(k / 100), f = k - whole * 100;
  if (f === 0) return sign + whole;
  return sign + whole + (f < 10 ? ".0" + f : f % 10 === 0 ? "." + f / 10 : "." + f);
}

// Path data of one ring: straight segments through float32 points.
export function ringData(coords, first, count, closed) {
  let d = "";
  for (let i = 0; i < count; i++) {
    const k = 2 * (first + i);
    d += (i ? "L" : "M") + num(coords[k]) + " " + num(coords[k + 1]);
  }
  return count && closed ? d + "Z" : d;
}

const M = 77, L = 76, Z = 90, SPACE = 32, MINUS = 45, DOT = 46, ZERO = 48;
// the two digits of 0..99, as ASCII
const PAIRS = new Uint8Array(200);
for (let i = 0; i < 100; i++) { PAIRS[2 * i] = ZERO + ((i / 10) | 0); PAIRS[2 * i + 1] = ZERO + (i % 10); }
// a number's text never exceeds this many bytes (String() of a double: 25)
const WIDEST = 32;
const digits = new Uint8Array(WIDEST);
const ascii = new TextDecoder();
let bytes = new Uint8Array(1 << 16);

// num(v) written at out[at]; returns the position after it.
function put(out, v, at) {
  let k = Math.round(v * 100);
  if (k < 0) { out[at++] = MINUS; k = -k; }
  if (!(k < 2147483648)) {  // large, infinite or not a number: rare
    const s = hundredths(k);
    for (let i = 0; i < s.length; i++) out[at++] = s.charCodeAt(i);
    return at;
  }
  // an int32 from here: integer arithmetic (-0 is printed "0", as num does)
  let whole = (k / 100) | 0;
  const f = k - whole * 100;
  if (whole < 100) {
    if (whole < 10) out[at++] = ZERO + whole;
    else { out[at++] = PAIRS[whole << 1]; out[at++] = PAIRS[(whole << 1) + 1]; }
  } else if (whole < 10000) {
    const hi = (whole / 100) | 0, lo = (whole - 100 * hi) << 1;
    if (hi < 10) out[at++] = ZERO + hi;
    else { out[at++] = PAIRS[hi << 1]; out[at++] = PAIRS[(hi << 1) + 1]; }
    out[at++] = PAIRS[lo]; out[at++] = PAIRS[lo + 1];
  } else {
    let n = 0;
    while (whole > 0) { const q = (whole / 10) | 0; digits[n++] = ZERO + whole - 10 * q; whole = q; }
    while (n > 0) out[at++] = digits[--n];
  }
  if (f !== 0) {
    const p = f << 1;
    out[at++] = DOT;
    out[at++] = PAIRS[p];
    if (PAIRS[p + 1] !== ZERO) out[at++] = PAIRS[p + 1];
  }
  return at;
}

// The path data of rings [first, count, closed] of coords (from point `base`):
// the concatenation of their ringData().
export function ringsData(coords, base, rings) {
  let need = 0;
  for (const r of rings) need += (2 * WIDEST + 2) * r[1] + 1;
  if (bytes.length < need) bytes = new Uint8Array(Math.max(need, 2 * bytes.length));
  const out = bytes;
  let at = 0;
  for (const [first, count, closed] of rings) {
    for (let i = 0; i < count; i++) {
      const k = 2 * (base + first + i);
      out[at++] = i ? L : M;
      at = put(out, coords[k], at);
      out[at++] = SPACE;
      at = put(out, coords[k + 1], at);
    }
    if (count && closed) out[at++] = Z;
  }
  return ascii.decode(out.subarray(0, at));
}
