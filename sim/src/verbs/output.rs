//! Writing a flight's files, shared by the indoor and the city flights: photos as PNG, tables
//! as CSV, and `summary.json` with its `result` as the line the binary ends with. Every file
//! goes through [`Outputs`], so it is written atomically and never over an input.

use aerie_agent::flying::vehicle::Image;
use aerie_agent::io::{OutputError, Outputs};
use std::path::Path;

/// Why a flight's files could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FlightOutputError {
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("cannot write a table: {0}")]
    Csv(#[from] csv::Error),
    #[error("cannot write the summary: {0}")]
    Json(#[from] serde_json::Error),
    #[error("cannot encode a photo as PNG: {0}")]
    Png(#[from] image::ImageError),
    #[error("a photo's pixels do not fill its size ({width}x{height})")]
    PhotoSize { width: u32, height: u32 },
}

/// `rows` as CSV (a header from the row type's field names), written to `path`.
pub fn write_csv<R: serde::Serialize>(
    path: &Path,
    rows: &[R],
    outputs: &Outputs,
) -> Result<(), FlightOutputError> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    for row in rows {
        csv.serialize(row)?;
    }
    let bytes = csv
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))?;
    outputs.write(path, &bytes)?;
    Ok(())
}

/// Writes `photo-N.png` for each photo and `summary.json` (with its `result` as the line the
/// binary ends with), atomically and never over an input.
pub fn write_photos_and_summary(
    dir: &Path,
    photos: &[Image],
    summary: &impl serde::Serialize,
    result_line: &str,
    outputs: &Outputs,
) -> Result<(), FlightOutputError> {
    for (i, image) in photos.iter().enumerate() {
        outputs.write(&dir.join(format!("photo-{i}.png")), &png_bytes(image)?)?;
    }
    let mut json = serde_json::to_value(summary)?;
    json["result"] = serde_json::Value::String(result_line.to_string());
    outputs.write(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
    )?;
    Ok(())
}

/// A photo as PNG bytes, so it is written like every other output.
pub fn png_bytes(image: &Image) -> Result<Vec<u8>, FlightOutputError> {
    let rgba = image::RgbaImage::from_raw(image.width, image.height, image.rgba.clone()).ok_or(
        FlightOutputError::PhotoSize {
            width: image.width,
            height: image.height,
        },
    )?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    rgba.write_to(&mut bytes, image::ImageFormat::Png)?;
    Ok(bytes.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn photos_and_summary_are_written_with_the_result_line() {
        let dir = tempfile::tempdir().unwrap();
        let photo = Image {
            width: 2,
            height: 1,
            rgba: vec![255, 0, 0, 255, 0, 0, 255, 255],
        };
        let summary = serde_json::json!({ "flight_time_s": 1.5, "result": null });
        write_photos_and_summary(
            dir.path(),
            &[photo],
            &summary,
            "result: success",
            &Outputs::default(),
        )
        .unwrap();
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(json["result"], "result: success");
        assert_eq!(json["flight_time_s"], 1.5);
        let png = image::open(dir.path().join("photo-0.png"))
            .unwrap()
            .to_rgba8();
        assert_eq!(png.dimensions(), (2, 1));
        assert_eq!(png.get_pixel(1, 0).0, [0, 0, 255, 255]);
    }

    #[test]
    fn a_photo_smaller_than_its_size_is_an_error_naming_the_size() {
        let photo = Image {
            width: 4,
            height: 4,
            rgba: vec![0; 8],
        };
        let err = png_bytes(&photo).unwrap_err();
        assert!(err.to_string().contains("4x4"), "{err}");
    }
}
