// GLTFLoader decodes images through the browser (createImageBitmap, URL.createObjectURL), which
// Node has not. This plugin stands in for that step only: each glTF texture becomes a 1x1 white
// DataTexture named after its image, so materials get their `map` as in a page and the rest of
// the file is read by GLTFLoader's own code.
export function nodeTextures(THREE) {
  return (parser) => ({
    name: 'arabesque_node_textures',
    loadTexture(index) {
      const texture = parser.json.textures[index];
      const image = parser.json.images?.[texture.source];
      const t = new THREE.DataTexture(new Uint8Array([255, 255, 255, 255]), 1, 1);
      t.name = image?.name ?? '';
      t.flipY = false;
      t.needsUpdate = true;
      return Promise.resolve(t);
    },
  });
}
