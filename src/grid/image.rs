//! The raster images of map formats: PGM (binary `P5` and plain `P2`, 8
//! bits) and PNG (any colour type; 16-bit samples at their high byte,
//! palettes expanded), decoded to 8-bit channels, row 0 on top.

/// A decoded image: `channels` values a pixel, 8 bits each, row 0 on top.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    /// 1 (grey), 2 (grey + alpha), 3 (RGB) or 4 (RGBA).
    pub channels: usize,
    pub data: Vec<u8>,
}

/// Why an image could not be decoded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImageError {
    #[error("{0}")]
    Invalid(String),
    #[error("the image has {cells} pixels, more than the limit of {max_cells}")]
    TooLarge { cells: u64, max_cells: u64 },
}

impl Image {
    /// Decodes a PGM (binary `P5` or plain `P2`, 8-bit) or a PNG (8 or 16
    /// bits, any colour type; 16-bit samples are taken at their high byte,
    /// palettes expanded).
    pub fn decode(bytes: &[u8], max_pixels: u64) -> Result<Self, ImageError> {
        if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
            decode_png(bytes, max_pixels)
        } else if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
            decode_pgm(bytes, max_pixels)
        } else {
            Err(ImageError::Invalid(
                "not a PGM (P5 or P2) or PNG image".into(),
            ))
        }
    }

    /// The values of pixel `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> &[u8] {
        let i = (y as usize * self.width as usize + x as usize) * self.channels;
        &self.data[i..i + self.channels]
    }
}

fn too_large(width: u64, height: u64, max_pixels: u64) -> Result<(), ImageError> {
    let cells = width.saturating_mul(height);
    if cells > max_pixels {
        return Err(ImageError::TooLarge {
            cells,
            max_cells: max_pixels,
        });
    }
    if width == 0 || height == 0 {
        return Err(ImageError::Invalid("the image is empty".into()));
    }
    Ok(())
}

fn decode_pgm(bytes: &[u8], max_pixels: u64) -> Result<Image, ImageError> {
    let bad = |m: &str| ImageError::Invalid(format!("PGM: {m}"));
    // The header: magic, width, height, maxval, separated by whitespace,
    // with `#` comments to the end of a line.
    let mut at = 2;
    let mut fields = [0u64; 3];
    for f in &mut fields {
        loop {
            while at < bytes.len() && bytes[at].is_ascii_whitespace() {
                at += 1;
            }
            if at < bytes.len() && bytes[at] == b'#' {
                while at < bytes.len() && bytes[at] != b'\n' {
                    at += 1;
                }
                continue;
            }
            break;
        }
        let start = at;
        while at < bytes.len() && bytes[at].is_ascii_digit() {
            at += 1;
        }
        *f = std::str::from_utf8(&bytes[start..at])
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad("the header needs width, height and maxval"))?;
    }
    let [width, height, maxval] = fields;
    if maxval == 0 || maxval > 255 {
        return Err(bad(&format!(
            "maxval {maxval} is not supported (8-bit images only)"
        )));
    }
    too_large(width, height, max_pixels)?;
    let n = (width * height) as usize;
    let scale = |v: u64| ((v * 255 + maxval / 2) / maxval) as u8;
    let data = if bytes.starts_with(b"P5") {
        // One whitespace byte ends the header.
        let body = bytes.get(at + 1..).unwrap_or(&[]);
        if body.len() < n {
            return Err(bad(&format!(
                "{} pixel bytes for {width} × {height}",
                body.len()
            )));
        }
        body[..n].iter().map(|&v| scale(u64::from(v))).collect()
    } else {
        let text = std::str::from_utf8(&bytes[at..]).map_err(|_| bad("P2 body is not text"))?;
        let values: Vec<u8> = text
            .split_ascii_whitespace()
            .take(n)
            .map(|t| t.parse::<u64>().ok().filter(|&v| v <= maxval).map(scale))
            .collect::<Option<_>>()
            .ok_or_else(|| bad("P2 pixel values must be integers up to maxval"))?;
        if values.len() < n {
            return Err(bad(&format!(
                "{} pixel values for {width} × {height}",
                values.len()
            )));
        }
        values
    };
    Ok(Image {
        width: width as u32,
        height: height as u32,
        channels: 1,
        data,
    })
}

fn decode_png(bytes: &[u8], max_pixels: u64) -> Result<Image, ImageError> {
    let bad = |m: String| ImageError::Invalid(format!("PNG: {m}"));
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    // Palettes become RGB(A), 16 bits become 8, and bit depths below 8 are unpacked.
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| bad(e.to_string()))?;
    let (width, height) = {
        let info = reader.info();
        (u64::from(info.width), u64::from(info.height))
    };
    too_large(width, height, max_pixels)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| bad("the image is too large".into()))?;
    let mut buf = vec![0; size];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| bad(e.to_string()))?;
    let channels = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err(bad("a palette that was not expanded".into())),
    };
    buf.truncate(frame.buffer_size());
    // Rows may be padded: keep width × channels bytes of each.
    let row = width as usize * channels;
    let data = if frame.line_size == row {
        buf
    } else {
        buf.chunks(frame.line_size)
            .flat_map(|r| r[..row].iter().copied())
            .collect()
    };
    Ok(Image {
        width: width as u32,
        height: height as u32,
        channels,
        data,
    })
}
