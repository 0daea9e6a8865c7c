//! The inputs of a rescaled set: listing image and mask files and pairing
//! them by relative name (the same rules as `score`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::dataset::list_masks;
use crate::error::{Error, Result};
use crate::io::is_image_file;

/// Where the inputs are and how image and mask files pair up.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    /// Directory of images (`.png`, `.jpg`, `.jpeg`), searched recursively.
    pub images: Option<PathBuf>,
    /// Directory of label masks (`.png`, `.npy`), searched recursively.
    pub masks: Option<PathBuf>,
    /// Suffix stripped from image stems before pairing (UMD: `_rgb`).
    pub image_suffix: Option<String>,
    /// Suffix stripped from mask stems before pairing (UMD: `_label`).
    pub mask_suffix: Option<String>,
    /// Rescale only the pairs and report unpaired files instead of failing.
    pub allow_missing: bool,
    /// Also read hidden files and folders (names starting with `.`).
    pub hidden: bool,
}

/// One unit of work: an image and/or a mask with the same key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Item {
    /// Relative path without extension (suffix stripped), `/`-separated.
    pub key: String,
    /// The image file, if images are rescaled.
    pub image: Option<PathBuf>,
    /// The mask file, if masks are rescaled.
    pub mask: Option<PathBuf>,
}

/// The items to rescale (sorted by key) and the files left unpaired.
#[derive(Debug, Clone, Default)]
pub struct Listing {
    /// Items sorted by key.
    pub items: Vec<Item>,
    /// Images without a mask (only with [`Sources::allow_missing`]).
    pub unpaired_images: Vec<PathBuf>,
    /// Masks without an image (only with [`Sources::allow_missing`]).
    pub unpaired_masks: Vec<PathBuf>,
}

/// Lists the image files under `root` by key, like
/// [`list_masks`](crate::dataset::list_masks) does for masks (hidden files
/// and folders are skipped unless `hidden`; two files with one key are an
/// error).
pub fn list_images(
    root: &Path,
    suffix: Option<&str>,
    hidden: bool,
) -> Result<BTreeMap<String, PathBuf>> {
    crate::dataset::list_files(
        root,
        suffix,
        hidden,
        is_image_file,
        "images",
        "image files (.png, .jpg or .jpeg)",
    )
}

/// Lists the items of `sources`: every image, every mask, or (both given)
/// the image/mask pairs with the same key. Unpaired files are an error naming
/// them unless [`Sources::allow_missing`] is set.
pub fn list_items(sources: &Sources) -> Result<Listing> {
    let images = match &sources.images {
        Some(dir) => Some(list_images(
            dir,
            sources.image_suffix.as_deref(),
            sources.hidden,
        )?),
        None => None,
    };
    let masks = match &sources.masks {
        Some(dir) => Some(list_masks(
            dir,
            sources.mask_suffix.as_deref(),
            sources.hidden,
        )?),
        None => None,
    };
    let mut listing = Listing::default();
    match (images, masks) {
        (None, None) => {
            return Err(Error::Config(
                "nothing to rescale: give --images and/or --masks".into(),
            ));
        }
        (Some(images), None) => {
            listing.items = images
                .into_iter()
                .map(|(key, image)| Item {
                    key,
                    image: Some(image),
                    mask: None,
                })
                .collect();
        }
        (None, Some(masks)) => {
            listing.items = masks
                .into_iter()
                .map(|(key, mask)| Item {
                    key,
                    image: None,
                    mask: Some(mask),
                })
                .collect();
        }
        (Some(images), Some(mut masks)) => {
            for (key, image) in images {
                match masks.remove(&key) {
                    Some(mask) => listing.items.push(Item {
                        key,
                        image: Some(image),
                        mask: Some(mask),
                    }),
                    None => listing.unpaired_images.push(image),
                }
            }
            listing.unpaired_masks = masks.into_values().collect();
            let unpaired = listing.unpaired_images.len() + listing.unpaired_masks.len();
            if listing.items.is_empty() || (unpaired > 0 && !sources.allow_missing) {
                return Err(Error::Pairing(describe_unpaired(sources, &listing)));
            }
        }
    }
    Ok(listing)
}

fn describe_unpaired(sources: &Sources, l: &Listing) -> String {
    let mut s = if l.items.is_empty() {
        "no image has a mask with the same relative name".to_string()
    } else {
        "unpaired files (use --allow-missing to rescale only the pairs)".to_string()
    };
    if sources.image_suffix.is_none() && sources.mask_suffix.is_none() {
        s.push_str(
            "; if names differ by a suffix such as `_rgb` / `_label`, use --image-suffix / --mask-suffix",
        );
    }
    for (what, files) in [("image", &l.unpaired_images), ("mask", &l.unpaired_masks)] {
        if files.is_empty() {
            continue;
        }
        s.push_str(&format!(
            "\n  {} {what} file(s) have no partner:",
            files.len()
        ));
        for f in files.iter().take(10) {
            s.push_str(&format!("\n    {}", f.display()));
        }
        if files.len() > 10 {
            s.push_str(&format!("\n    … and {} more", files.len() - 10));
        }
    }
    s
}
