//! Unit tests of `src/scene/gltf_read.rs`.

use super::*;

#[test]
fn data_uris_and_percent_escapes_decode() {
    assert_eq!(data_uri("data:application/octet-stream;base64,AAEC").unwrap().unwrap(), vec![0, 1, 2]);
    assert!(data_uri("data:text/plain,abc").unwrap().is_err());
    assert!(data_uri("buffer.bin").is_none());
    assert_eq!(uri_path("my%20buffer.bin").unwrap(), "my buffer.bin");
    assert!(uri_path("bad%2").is_err());
}
