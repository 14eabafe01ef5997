//! The scene on the GPU: one vertex and one index buffer, the surface textures, a
//! descriptor set per material (its albedo, normal and metallic-roughness textures), and
//! one draw per mesh.

use std::sync::Arc;

use ash::vk;
use glam::{Mat4, Vec3};

use crate::error::Result;
use crate::scene::{proxy, Scene, Vertex};
use crate::vk::{
    pipeline, upload, Binding, Buffer, DescriptorPool, DescriptorSetLayout, Device, Image, ImageDesc, PipelineLayout,
    Recorder, Sampler, VertexLayout, Write,
};

pub use super::interface::DrawPush;

impl DrawPush {
    pub fn bytes(&self) -> &[u8] {
        bytemuck::bytes_of(self)
    }
}

/// Which of a mesh's triangles a pass draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Triangles {
    /// Every triangle, in vertex-cache order.
    Mesh,
    /// The coarse proxy (`scene::proxy::depth_proxy`): for a pass that keeps depth only.
    DepthProxy,
}

/// One mesh to draw.
pub struct Draw {
    pub first_index: u32,
    pub index_count: u32,
    /// The proxy's triangles in the same index buffer (the mesh's own range where
    /// simplifying removes too little).
    pub proxy_first_index: u32,
    pub proxy_index_count: u32,
    pub vertex_offset: i32,
    /// The descriptor set of its material's textures (set 1 of the G-buffer pass, and of
    /// the depth passes where the scene has cut-outs).
    pub texture_set: vk::DescriptorSet,
    /// Its albedo texture has holes (an alpha cutoff and texels below it): every depth
    /// pass tests the texture, and it has no depth proxy.
    pub masked: bool,
    /// Model matrix and material, except for the main model's rotation.
    pub push: DrawPush,
    pub main: bool,
    /// World-space bounding sphere (centre, radius), valid at any main-model rotation.
    pub bounds: (Vec3, f32),
}

/// The scene's GPU resources.
pub struct GpuScene {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub draws: Vec<Draw>,
    /// Layout of a material's texture set: binding 0 the albedo map (sRGB), 1 the normal
    /// map and 2 the metallic-roughness map (linear).
    pub texture_layout: DescriptorSetLayout,
    /// Some draw is masked: the depth passes draw with the alpha test.
    pub has_masked: bool,
    _texture_pool: DescriptorPool,
    _textures: Vec<Image>,
    _sampler: Sampler,
    /// Pivot of the main model's rotation: the centre of its world bounds.
    pub main_pivot: Vec3,
}

/// Vertex layout of [`Vertex`]: position, normal, uv, tangent; or the position alone.
pub fn vertex_layout(position_only: bool) -> VertexLayout {
    let mut attributes = vec![(0, vk::Format::R32G32B32_SFLOAT, 0)];
    if !position_only {
        attributes.push((1, vk::Format::R32G32B32_SFLOAT, 12));
        attributes.push((2, vk::Format::R32G32_SFLOAT, 24));
        attributes.push((3, vk::Format::R32G32B32A32_SFLOAT, 32));
    }
    VertexLayout { stride: std::mem::size_of::<Vertex>() as u32, attributes }
}

impl GpuScene {
    /// Uploads `scene`. Fails cleanly (with the byte count) when GPU memory runs out.
    pub fn new(device: &Arc<Device>, scene: &Scene) -> Result<GpuScene> {
        let vertex_count: usize = scene.meshes.iter().map(|m| m.vertices.len()).sum();
        let index_count: usize = scene.meshes.iter().map(|m| m.indices.len()).sum();
        let mut vertices: Vec<Vertex> = Vec::with_capacity(vertex_count);
        let mut indices: Vec<u32> = Vec::with_capacity(index_count);
        let mut ranges = Vec::new();
        let masked_material: Vec<bool> = scene
            .materials
            .iter()
            .map(|m| match m.alpha_cutoff {
                None => false,
                Some(cutoff) => {
                    let alpha = |t: &crate::scene::Texture| {
                        t.rgba.iter().skip(3).step_by(4).map(|a| *a as f32 / 255.0).fold(1.0f32, f32::min)
                    };
                    m.texture.map(|t| alpha(&scene.textures[t])).unwrap_or(1.0) < cutoff
                }
            })
            .collect();
        for m in &scene.meshes {
            let first = indices.len() as u32;
            if m.indices.len() / 3 > proxy::MAX_OPTIMIZED_TRIANGLES {
                log::info!(
                    "{}: {} triangles, over {}: drawn as loaded (no cache order, no depth proxy)",
                    m.name,
                    m.indices.len() / 3,
                    proxy::MAX_OPTIMIZED_TRIANGLES
                );
            }
            indices.extend(proxy::cache_order(&m.indices, m.vertices.len()));
            // A cut-out's holes are in its texture, not its triangles: no proxy.
            let proxy = if masked_material[m.material] {
                None
            } else {
                proxy::depth_proxy(&m.vertices, &m.indices, proxy::PROXY_RELATIVE_ERROR)
            };
            let proxy_range = match proxy {
                None => (first, m.indices.len() as u32),
                Some((proxy, error)) => {
                    log::info!(
                        "{}: depth proxy of {} triangles for {} (error {:.2e} of its extent)",
                        m.name,
                        proxy.len() / 3,
                        m.indices.len() / 3,
                        error
                    );
                    let at = indices.len() as u32;
                    indices.extend_from_slice(&proxy);
                    (at, proxy.len() as u32)
                }
            };
            ranges.push((first, m.indices.len() as u32, vertices.len() as i32, proxy_range));
            vertices.extend_from_slice(&m.vertices);
        }
        let vbytes: &[u8] = bytemuck::cast_slice(&vertices);
        let ibytes: &[u8] = bytemuck::cast_slice(&indices);
        let vertex_buffer = upload::buffer(device, "scene vertices", vk::BufferUsageFlags::VERTEX_BUFFER, vbytes)?;
        let index_buffer = upload::buffer(device, "scene indices", vk::BufferUsageFlags::INDEX_BUFFER, ibytes)?;

        // Textures: the scene's, then a white one in sRGB for untextured albedo, a flat
        // normal (0, 0, 1) and a white one as data for materials without those maps.
        // Surface textures tile in u and v (glTF's default wrap, and OBJ's uv beyond 1).
        let sampler = Sampler::new(device, true, true, true, "surface texture sampler")?;
        let mut textures = Vec::new();
        let mut sources: Vec<(String, u32, u32, Vec<u8>, bool)> =
            scene.textures.iter().map(|t| (t.name.clone(), t.width, t.height, t.rgba.clone(), t.srgb)).collect();
        let white = sources.len();
        sources.push(("white".into(), 1, 1, vec![255; 4], true));
        let flat_normal = sources.len();
        sources.push(("flat normal".into(), 1, 1, vec![128, 128, 255, 255], false));
        let white_data = sources.len();
        sources.push(("white data".into(), 1, 1, vec![255; 4], false));
        for (name, w, h, rgba, srgb) in &sources {
            let format = if *srgb { vk::Format::R8G8B8A8_SRGB } else { vk::Format::R8G8B8A8_UNORM };
            let image = Image::new(
                device,
                ImageDesc::new_2d(
                    format!("texture {name}"),
                    format,
                    *w,
                    *h,
                    vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
                ),
            )?;
            upload::image(device, &image, std::slice::from_ref(rgba))?;
            textures.push(image);
        }
        let bindings = [Binding::fragment_image(0), Binding::fragment_image(1), Binding::fragment_image(2)];
        let texture_layout = DescriptorSetLayout::new(device, &bindings, "material texture layout")?;
        let pool =
            DescriptorPool::new(device, scene.materials.len().max(1) as u32, &bindings, "material texture pool")?;
        let mut sets = Vec::new();
        for m in &scene.materials {
            let set = pool.allocate(&texture_layout, &format!("material {}", m.name))?;
            let view = |t: usize| textures[t].view;
            let albedo = m.texture.unwrap_or(white);
            let normal = m.normal_texture.map(|(t, _)| t).unwrap_or(flat_normal);
            let mr = m.metallic_roughness.as_ref().map(|mr| mr.texture).unwrap_or(white_data);
            pipeline::write_set(
                device,
                set,
                &[
                    Write::Image { binding: 0, view: view(albedo), sampler: sampler.raw },
                    Write::Image { binding: 1, view: view(normal), sampler: sampler.raw },
                    Write::Image { binding: 2, view: view(mr), sampler: sampler.raw },
                ],
            );
            sets.push(set);
        }

        let mut draws = Vec::new();
        for (m, (first_index, index_count, vertex_offset, proxy)) in scene.meshes.iter().zip(ranges) {
            let mat = &scene.materials[m.material];
            let masked = masked_material[m.material];
            // With a metallic-roughness texture the shader mixes albedo and F0 per texel
            // from the base colour; without, the material's values hold.
            let (albedo, surface_mr) = match &mat.metallic_roughness {
                Some(mr) => (mr.base_colour, [mr.metallic, mr.roughness]),
                None => (mat.albedo, [-1.0, 0.0]),
            };
            draws.push(Draw {
                first_index,
                index_count,
                proxy_first_index: proxy.0,
                proxy_index_count: proxy.1,
                vertex_offset,
                texture_set: sets[m.material],
                masked,
                push: DrawPush {
                    model: m.transform.to_cols_array(),
                    albedo: albedo.extend(1.0).to_array(),
                    specular: mat.specular.extend(mat.roughness).to_array(),
                    flags: [if mat.bounce { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
                    surface: [
                        if masked { mat.alpha_cutoff.unwrap_or(0.0) } else { 0.0 },
                        mat.normal_texture.map(|(_, s)| s).unwrap_or(0.0),
                        surface_mr[0],
                        surface_mr[1],
                    ],
                },
                main: m.main,
                bounds: (Vec3::ZERO, 0.0),
            });
        }

        let mut lo = Vec3::splat(f32::MAX);
        let mut hi = Vec3::splat(f32::MIN);
        for m in scene.meshes.iter().filter(|m| m.main) {
            for v in &m.vertices {
                let p = m.transform.transform_point3(Vec3::from(v.position));
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        let main_pivot = if lo.x <= hi.x { (lo + hi) * 0.5 } else { Vec3::ZERO };
        for (d, m) in draws.iter_mut().zip(&scene.meshes) {
            let world: Vec<Vec3> =
                m.vertices.iter().map(|v| m.transform.transform_point3(Vec3::from(v.position))).collect();
            // The main model turns about the vertical through the pivot: a sphere around
            // the pivot holds it at every angle.
            let centre = if m.main {
                main_pivot
            } else {
                let (l, h) = world
                    .iter()
                    .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), p| (l.min(*p), h.max(*p)));
                (l + h) * 0.5
            };
            let radius = world.iter().map(|p| (*p - centre).length()).fold(0.0, f32::max);
            d.bounds = (centre, radius);
        }
        Ok(GpuScene {
            vertices: vertex_buffer,
            indices: index_buffer,
            draws,
            texture_layout,
            has_masked: masked_material.iter().any(|m| *m),
            _texture_pool: pool,
            _textures: textures,
            _sampler: sampler,
            main_pivot,
        })
    }

    /// Bytes of GPU memory the scene holds.
    pub fn bytes(&self) -> u64 {
        self.vertices.bytes() + self.indices.bytes() + self._textures.iter().map(|t| t.bytes).sum::<u64>()
    }

    /// The push constants of `draw` with the main model turned by `main_rotation_deg`
    /// about the vertical axis through its centre.
    pub fn push_for(&self, draw: &Draw, main_rotation_deg: f32) -> DrawPush {
        let mut push = draw.push;
        if draw.main && main_rotation_deg != 0.0 {
            let spin = Mat4::from_translation(self.main_pivot)
                * Mat4::from_rotation_y(main_rotation_deg.to_radians())
                * Mat4::from_translation(-self.main_pivot);
            push.model = (spin * Mat4::from_cols_array(&draw.push.model)).to_cols_array();
        }
        push
    }

    /// Binds the vertex and index buffers and records every draw, binding each texture
    /// set at `texture_set_index` when given (the G-buffer) or none (depth-only passes).
    /// `specular` off draws every surface with F0 = 0 (the Lambertian terms alone).
    /// `view_slot` goes to the vertex shader in `flags.y` (e.g. a cube-map face); draws
    /// for which `visible` is false are skipped; `triangles` picks each mesh's own or its
    /// proxy's.
    #[allow(clippy::too_many_arguments)]
    pub fn record_draws(
        &self,
        rec: &Recorder<'_>,
        layout: &PipelineLayout,
        triangles: Triangles,
        texture_set_index: Option<u32>,
        main_rotation_deg: f32,
        specular: bool,
        view_slot: u32,
        visible: &dyn Fn(&Draw) -> bool,
    ) {
        rec.bind_mesh_buffers(&self.vertices, &self.indices);
        for d in self.draws.iter().filter(|d| visible(d)) {
            if let Some(index) = texture_set_index {
                rec.bind_graphics_sets(layout, index, &[d.texture_set]);
            }
            let mut push = self.push_for(d, main_rotation_deg);
            push.flags[1] = view_slot as f32;
            if !specular {
                // F0 = 0: every GGX term skips the surface (has_specular), Fresnel's
                // grazing rise included; the roughness in w is kept.
                push.specular[..3].fill(0.0);
            }
            rec.push_constants(layout, push.bytes());
            let (first, count) = match triangles {
                Triangles::Mesh => (d.first_index, d.index_count),
                Triangles::DepthProxy => (d.proxy_first_index, d.proxy_index_count),
            };
            rec.draw_indexed(count, first, d.vertex_offset);
        }
    }
}
