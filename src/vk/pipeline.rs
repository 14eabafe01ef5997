//! Render passes, framebuffers, descriptor sets and graphics pipelines.

use std::sync::Arc;

use ash::vk;

use super::{
    DescriptorPool, DescriptorSetLayout, Device, Framebuffer, Pipeline, PipelineLayout, RenderPass, ShaderModule,
};
use crate::error::{Error, Result, VkContext};

/// How a render pass begins with one attachment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// Cleared to the value given at begin.
    Clear,
    /// Every texel is overwritten by the pass (full-screen triangle): old contents dropped.
    Overwrite,
    /// Kept: the pass writes some channels over an earlier pass's result.
    Keep,
}

/// One attachment of a render pass: a format and how it starts.
#[derive(Clone, Copy, Debug)]
pub struct AttachmentDesc {
    pub format: vk::Format,
    pub load: Load,
    /// The layout the executor leaves the image in while the pass runs.
    pub layout: vk::ImageLayout,
}

impl RenderPass {
    /// A single-subpass render pass whose attachments stay in the layouts the executor
    /// put them in: layout changes and dependencies are the executor's barriers.
    pub fn new(
        device: &Arc<Device>,
        colors: &[AttachmentDesc],
        depth: Option<AttachmentDesc>,
        name: &str,
    ) -> Result<RenderPass> {
        let mut attachments = Vec::new();
        let mut color_refs = Vec::new();
        for c in colors {
            color_refs.push(vk::AttachmentReference::default().attachment(attachments.len() as u32).layout(c.layout));
            attachments.push(attachment(c));
        }
        let depth_ref = depth.map(|d| {
            let r = vk::AttachmentReference::default().attachment(attachments.len() as u32).layout(d.layout);
            attachments.push(attachment(&d));
            r
        });
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs);
        if let Some(d) = depth_ref.as_ref() {
            subpass = subpass.depth_stencil_attachment(d);
        }
        let subpasses = [subpass];
        // A pass that keeps its attachment writes over what an earlier render pass wrote
        // in the same pass of the frame, with no executor barrier in between: the render
        // pass itself orders those colour writes before its load and writes. Clearing
        // passes carry the same dependency (redundant after the executor's barrier), so
        // that a clearing and a keeping variant stay compatible (one framebuffer, one
        // set of pipelines).
        let keeps = colors.iter().any(|c| matches!(c.load, Load::Keep | Load::Clear));
        let dependencies = [vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .dst_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE)];
        let mut info = vk::RenderPassCreateInfo::default().attachments(&attachments).subpasses(&subpasses);
        if keeps {
            info = info.dependencies(&dependencies);
        }
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_render_pass(&info, None) }.vk("vkCreateRenderPass")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { RenderPass::from_raw(device, raw, name) })
    }
}

fn attachment(a: &AttachmentDesc) -> vk::AttachmentDescription {
    vk::AttachmentDescription::default()
        .format(a.format)
        .samples(vk::SampleCountFlags::TYPE_1)
        .load_op(match a.load {
            Load::Clear => vk::AttachmentLoadOp::CLEAR,
            Load::Overwrite => vk::AttachmentLoadOp::DONT_CARE,
            Load::Keep => vk::AttachmentLoadOp::LOAD,
        })
        .store_op(vk::AttachmentStoreOp::STORE)
        .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
        .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
        .initial_layout(a.layout)
        .final_layout(a.layout)
}

impl Framebuffer {
    /// A framebuffer of `views` for `render_pass`.
    pub fn new(
        device: &Arc<Device>,
        render_pass: &RenderPass,
        views: &[vk::ImageView],
        extent: vk::Extent2D,
        name: &str,
    ) -> Result<Framebuffer> {
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass.raw)
            .attachments(views)
            .width(extent.width)
            .height(extent.height)
            .layers(1);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { Framebuffer::from_raw(device, raw, name) })
    }
}

impl ShaderModule {
    /// A shader module from embedded SPIR-V bytes.
    pub fn new(device: &Arc<Device>, spirv: &[u8], name: &str) -> Result<ShaderModule> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| Error::Settings(format!("shader {name}: invalid SPIR-V: {e}")))?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { ShaderModule::from_raw(device, raw, name) })
    }
}

/// One binding of a descriptor-set layout.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    pub binding: u32,
    pub kind: vk::DescriptorType,
    pub count: u32,
    pub stages: vk::ShaderStageFlags,
}

impl Binding {
    /// A combined image sampler visible to the fragment shader.
    pub const fn fragment_image(binding: u32) -> Binding {
        Binding {
            binding,
            kind: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            count: 1,
            stages: vk::ShaderStageFlags::FRAGMENT,
        }
    }
}

impl DescriptorSetLayout {
    /// A layout of `bindings`.
    pub fn new(device: &Arc<Device>, bindings: &[Binding], name: &str) -> Result<DescriptorSetLayout> {
        let raw_bindings: Vec<_> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind)
                    .descriptor_count(b.count)
                    .stage_flags(b.stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&raw_bindings);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_descriptor_set_layout(&info, None) }.vk("vkCreateDescriptorSetLayout")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { DescriptorSetLayout::from_raw(device, raw, name) })
    }
}

impl DescriptorPool {
    /// A pool with room for `sets` sets of `layouts_bindings` kinds.
    pub fn new(device: &Arc<Device>, sets: u32, bindings: &[Binding], name: &str) -> Result<DescriptorPool> {
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for b in bindings {
            match sizes.iter_mut().find(|s| s.ty == b.kind) {
                Some(s) => s.descriptor_count += b.count * sets,
                None => sizes.push(vk::DescriptorPoolSize { ty: b.kind, descriptor_count: b.count * sets }),
            }
        }
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(sets.max(1)).pool_sizes(&sizes);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_descriptor_pool(&info, None) }.vk("vkCreateDescriptorPool")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { DescriptorPool::from_raw(device, raw, name) })
    }

    /// Allocates one set of `layout`.
    pub fn allocate(&self, layout: &DescriptorSetLayout, name: &str) -> Result<vk::DescriptorSet> {
        let layouts = [layout.raw];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.raw).set_layouts(&layouts);
        // SAFETY: the pool and layout are live objects of this device; the pool was sized for its sets.
        let set = unsafe { self.device.raw.allocate_descriptor_sets(&info) }.vk("vkAllocateDescriptorSets")?[0];
        self.device.set_name(set, name);
        Ok(set)
    }
}

/// One descriptor to write.
pub enum Write {
    /// A sampled image in SHADER_READ_ONLY_OPTIMAL.
    Image { binding: u32, view: vk::ImageView, sampler: vk::Sampler },
    /// A uniform buffer range.
    Uniform { binding: u32, buffer: vk::Buffer, offset: u64, range: u64 },
    /// A storage buffer range.
    Storage { binding: u32, buffer: vk::Buffer, offset: u64, range: u64 },
}

/// Writes descriptors into `set`.
pub fn write_set(device: &Device, set: vk::DescriptorSet, writes: &[Write]) {
    let mut image_infos = Vec::with_capacity(writes.len());
    let mut buffer_infos = Vec::with_capacity(writes.len());
    for w in writes {
        match *w {
            Write::Image { view, sampler, .. } => image_infos.push([vk::DescriptorImageInfo {
                sampler,
                image_view: view,
                image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            }]),
            Write::Uniform { buffer, offset, range, .. } | Write::Storage { buffer, offset, range, .. } => {
                buffer_infos.push([vk::DescriptorBufferInfo { buffer, offset, range }])
            }
        }
    }
    let (mut i, mut b) = (0, 0);
    let raw: Vec<vk::WriteDescriptorSet> = writes
        .iter()
        .map(|w| match *w {
            Write::Image { binding, .. } => {
                i += 1;
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(&image_infos[i - 1])
            }
            Write::Uniform { binding, .. } => {
                b += 1;
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                    .buffer_info(&buffer_infos[b - 1])
            }
            Write::Storage { binding, .. } => {
                b += 1;
                vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(binding)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(&buffer_infos[b - 1])
            }
        })
        .collect();
    // SAFETY: the sets, views, samplers and buffers written are live objects of this device; no command buffer using the set is pending (the owner rewrites only when built).
    unsafe { device.raw.update_descriptor_sets(&raw, &[]) };
}

impl PipelineLayout {
    /// A layout of `sets` with one push-constant range of `push_bytes` for vertex + fragment.
    pub fn new(
        device: &Arc<Device>,
        sets: &[&DescriptorSetLayout],
        push_bytes: u32,
        name: &str,
    ) -> Result<PipelineLayout> {
        let raw_sets: Vec<_> = sets.iter().map(|s| s.raw).collect();
        let ranges = [vk::PushConstantRange {
            stage_flags: vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
            offset: 0,
            size: push_bytes,
        }];
        let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(&raw_sets);
        if push_bytes > 0 {
            info = info.push_constant_ranges(&ranges);
        }
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { PipelineLayout::from_raw(device, raw, name) })
    }
}

/// The vertex layout of a mesh pipeline: interleaved attributes of one binding.
#[derive(Clone, Debug)]
pub struct VertexLayout {
    pub stride: u32,
    /// (location, format, offset)
    pub attributes: Vec<(u32, vk::Format, u32)>,
}

/// Everything a graphics pipeline is made from. Viewport and scissor are dynamic.
pub struct GraphicsDesc<'a> {
    pub name: &'a str,
    pub vertex_spirv: &'a [u8],
    pub fragment_spirv: Option<&'a [u8]>,
    pub layout: &'a PipelineLayout,
    pub render_pass: &'a RenderPass,
    pub color_count: u32,
    /// `None`: a full-screen triangle generated from `gl_VertexIndex`.
    pub vertices: Option<VertexLayout>,
    pub cull: vk::CullModeFlags,
    pub depth_test: bool,
    pub depth_write: bool,
    /// Which fragment the depth test keeps: `LESS_OR_EQUAL` for the nearest with
    /// standard depth, `GREATER_OR_EQUAL` with reversed depth (1 at near, 0 at far).
    pub depth_compare: vk::CompareOp,
    /// (constant factor, slope factor) of hardware depth bias.
    pub depth_bias: Option<(f32, f32)>,
    /// Fragment specialisation constants: (constant id, value).
    pub specialization: &'a [(u32, u32)],
    /// Channels the colour attachments receive (RGBA unless a pass writes fewer).
    pub color_write_mask: vk::ColorComponentFlags,
    /// How the fragment's colour combines with the attachment's.
    pub blend: Blend,
}

/// Colour blending of a pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Blend {
    /// The fragment replaces the attachment's value.
    None,
    /// The fragment is added to the attachment's value (accumulation).
    Additive,
    /// Each component keeps the smaller of the fragment's and the attachment's (a
    /// nearest-value buffer without a depth test).
    Min,
}

impl Pipeline {
    /// Builds a graphics pipeline.
    pub fn graphics(device: &Arc<Device>, desc: &GraphicsDesc<'_>) -> Result<Pipeline> {
        let vs = ShaderModule::new(device, desc.vertex_spirv, &format!("{} vs", desc.name))?;
        let fs = match desc.fragment_spirv {
            Some(spirv) => Some(ShaderModule::new(device, spirv, &format!("{} fs", desc.name))?),
            None => None,
        };
        let entries: Vec<vk::SpecializationMapEntry> = desc
            .specialization
            .iter()
            .enumerate()
            .map(|(i, (id, _))| vk::SpecializationMapEntry { constant_id: *id, offset: (i * 4) as u32, size: 4 })
            .collect();
        let values: Vec<u8> = desc.specialization.iter().flat_map(|(_, v)| v.to_ne_bytes()).collect();
        let spec = vk::SpecializationInfo::default().map_entries(&entries).data(&values);
        let mut stages = vec![vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::VERTEX)
            .module(vs.raw)
            .name(c"main")];
        if let Some(fs) = &fs {
            stages.push(
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(vk::ShaderStageFlags::FRAGMENT)
                    .module(fs.raw)
                    .name(c"main")
                    .specialization_info(&spec),
            );
        }
        let (bindings, attributes) = match &desc.vertices {
            Some(v) => (
                vec![vk::VertexInputBindingDescription {
                    binding: 0,
                    stride: v.stride,
                    input_rate: vk::VertexInputRate::VERTEX,
                }],
                v.attributes
                    .iter()
                    .map(|(location, format, offset)| vk::VertexInputAttributeDescription {
                        location: *location,
                        binding: 0,
                        format: *format,
                        offset: *offset,
                    })
                    .collect::<Vec<_>>(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let mut raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        if let Some((constant, slope)) = desc.depth_bias {
            raster = raster.depth_bias_enable(true).depth_bias_constant_factor(constant).depth_bias_slope_factor(slope);
        }
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test)
            .depth_write_enable(desc.depth_write)
            .depth_compare_op(desc.depth_compare);
        let blend_attachments: Vec<_> = (0..desc.color_count)
            .map(|_| {
                let state = vk::PipelineColorBlendAttachmentState::default().color_write_mask(desc.color_write_mask);
                // Both factors ONE: ADD sums, MIN ignores the factors.
                let op = match desc.blend {
                    Blend::None => return state.blend_enable(false),
                    Blend::Additive => vk::BlendOp::ADD,
                    Blend::Min => vk::BlendOp::MIN,
                };
                state
                    .blend_enable(true)
                    .src_color_blend_factor(vk::BlendFactor::ONE)
                    .dst_color_blend_factor(vk::BlendFactor::ONE)
                    .color_blend_op(op)
                    .src_alpha_blend_factor(vk::BlendFactor::ONE)
                    .dst_alpha_blend_factor(vk::BlendFactor::ONE)
                    .alpha_blend_op(op)
            })
            .collect();
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout.raw)
            .render_pass(desc.render_pass.raw)
            .subpass(0);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) }
            .map_err(|(_, result)| Error::Vk { call: "vkCreateGraphicsPipelines", result })?[0];
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { Pipeline::from_raw(device, raw, desc.name) })
    }
}

/// Sets a viewport and scissor covering `extent` (Y down, as Vulkan's default).
pub fn set_viewport(device: &Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    set_viewport_scissor(device, cmd, extent, vk::Rect2D { offset: vk::Offset2D::default(), extent });
}

/// A viewport over all of `extent` (fragment coordinates are the image's pixels) with
/// drawing limited to `scissor`.
pub fn set_viewport_scissor(device: &Device, cmd: vk::CommandBuffer, extent: vk::Extent2D, scissor: vk::Rect2D) {
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    // SAFETY: a recording command buffer of this device; every pipeline has dynamic
    // viewport and scissor state.
    unsafe {
        device.raw.cmd_set_viewport(cmd, 0, &[viewport]);
        device.raw.cmd_set_scissor(cmd, 0, &[scissor]);
    }
}
