// Loads KTX2 files with three.js's own KTX2Loader and writes every mip level the loader
// gives, as its bytes, for tests/readers.rs to compare with the PNG export.
//
//   node ktx2_levels.mjs SPEC.json OUT_DIR
//
// SPEC.json is a list of files: { "path": "...", "name": "b8-rgba-normal" }. For each,
// the texture's mipmaps are written to OUT_DIR/NAME_K.raw, level K's `data` as the
// loader holds it (bytes for 8-bit formats and BC4/BC5 blocks, which three.js hands to
// the GPU undecoded; half floats as 16-bit little-endian words). Prints one JSON object:
//   { "three": REVISION, "files": [ { "name", "format", "type", "width", "height",
//     "levels": [ { "width", "height", "path" } ], "error": null or "message" } ] }
// with "format" and "type" the names of three.js's constants.

import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import * as THREE from 'three';
import { KTX2Loader } from 'three/examples/jsm/loaders/KTX2Loader.js';

function parse(loader, buffer) {
	return new Promise((resolve, reject) => loader.parse(buffer, resolve, reject));
}

// The name of a three.js constant of `value` among `names`.
function constantName(value, names) {
	return names.find((n) => THREE[n] === value) ?? `unknown ${value}`;
}

const FORMATS = ['RedFormat', 'RGFormat', 'RGBAFormat', 'RED_RGTC1_Format', 'RED_GREEN_RGTC2_Format'];
const TYPES = ['UnsignedByteType', 'HalfFloatType', 'FloatType'];

async function load(loader, spec, outDir) {
	const bytes = readFileSync(spec.path);
	// A fresh ArrayBuffer holding only this file: the loader views levels through
	// buffer offsets, and a Buffer from readFileSync may sit inside a larger pool.
	const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
	const texture = await parse(loader, buffer);
	const levels = texture.mipmaps.map((m, k) => {
		const path = join(outDir, `${spec.name}_${k}.raw`);
		writeFileSync(path, new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));
		return { width: m.width, height: m.height, path };
	});
	return {
		name: spec.name,
		format: constantName(texture.format, FORMATS),
		type: constantName(texture.type, TYPES),
		width: texture.image.width,
		height: texture.image.height,
		levels,
		error: null,
	};
}

const specs = JSON.parse(readFileSync(process.argv[2], 'utf8'));
const outDir = process.argv[3];
const loader = new KTX2Loader();
// A renderer is needed only to pick Basis transcode targets; these files need none.
loader.detectSupport({ isWebGPURenderer: false, extensions: { has: () => false }, capabilities: {} });
const files = [];
for (const spec of specs) {
	try {
		files.push(await load(loader, spec, outDir));
	} catch (e) {
		files.push({ name: spec.name, error: `not loaded: ${e && e.message ? e.message : e}` });
	}
}
console.log(JSON.stringify({ three: THREE.REVISION, files }));
