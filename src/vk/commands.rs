//! Command pools, command buffers and one-shot submissions (uploads, read-backs).

use std::sync::Arc;

use ash::vk;

use super::{CommandPool, Device, Fence, Recorder};
use crate::error::{Result, VkContext};

impl CommandPool {
    /// A pool on the device's queue family whose buffers can be reset one by one.
    pub fn new(device: &Arc<Device>, name: &str) -> Result<CommandPool> {
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(device.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { CommandPool::from_raw(device, raw, name) })
    }

    /// Allocates one primary command buffer (freed with the pool).
    pub fn allocate(&self, name: &str) -> Result<vk::CommandBuffer> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.raw)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool and layout are live objects of this device; the pool was sized for its sets.
        let cmd = unsafe { self.device.raw.allocate_command_buffers(&info) }.vk("vkAllocateCommandBuffers")?[0];
        self.device.set_name(cmd, name);
        Ok(cmd)
    }
}

/// Begins `cmd`, a command buffer allocated by a [`CommandPool`] of `device` (which
/// resets buffers one by one), for one submission; returns its recorder.
pub fn begin(device: &Device, cmd: vk::CommandBuffer) -> Result<Recorder<'_>> {
    // SAFETY: `cmd` comes from a pool of this device created with RESET_COMMAND_BUFFER
    // (CommandPool::new), and the caller has waited for its last submission (the frame's
    // fence, or one_shot's).
    unsafe {
        device.raw.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
        device
            .raw
            .begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .vk("vkBeginCommandBuffer")?;
        // SAFETY: just begun, on this device.
        Ok(Recorder::new(device, cmd))
    }
}

/// Ends `cmd` and submits it with optional semaphores, signalling `fence`.
pub fn submit(
    device: &Device,
    cmd: vk::CommandBuffer,
    wait: &[(vk::Semaphore, vk::PipelineStageFlags2)],
    signal: &[vk::Semaphore],
    fence: vk::Fence,
) -> Result<()> {
    // SAFETY: a command buffer in the recording state (begun by begin), not in a render pass.
    unsafe { device.raw.end_command_buffer(cmd) }.vk("vkEndCommandBuffer")?;
    let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
    let waits: Vec<_> =
        wait.iter().map(|(s, stage)| vk::SemaphoreSubmitInfo::default().semaphore(*s).stage_mask(*stage)).collect();
    let signals: Vec<_> = signal
        .iter()
        .map(|s| vk::SemaphoreSubmitInfo::default().semaphore(*s).stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS))
        .collect();
    let info = vk::SubmitInfo2::default()
        .command_buffer_infos(&cmds)
        .wait_semaphore_infos(&waits)
        .signal_semaphore_infos(&signals);
    device.queue_submit2(&[info], fence)
}

/// Records `f` into a fresh command buffer, submits it and waits for it to finish.
/// For uploads and read-backs, never in the frame loop.
pub fn one_shot<R>(device: &Arc<Device>, name: &str, f: impl FnOnce(Recorder<'_>) -> Result<R>) -> Result<R> {
    let pool = CommandPool::new(device, name)?;
    let cmd = pool.allocate(name)?;
    let result = f(begin(device, cmd)?)?;
    let fence = Fence::new(device, false, name)?;
    submit(device, cmd, &[], &[], fence.raw)?;
    fence.wait()?;
    Ok(result)
}
