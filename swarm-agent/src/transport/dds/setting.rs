//! The Cyclone configuration a run's processes hand to `dds_create_domain`: Cyclone's
//! documented defaults, or its configuration for one machine (loopback only, unicast data).

/// Which Cyclone configuration the processes of a run use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// Cyclone's documented defaults (`dds_create_domain` with an empty configuration):
    /// discovery by multicast on the machine's preferred interface, data by unicast.
    Defaults,
    /// Cyclone's configuration for one machine: only the loopback interface
    /// (`General/Interfaces/NetworkInterface[@address]` = 127.0.0.1, with `multicast` =
    /// true: Linux delivers multicast on loopback though `lo` does not advertise it) and
    /// multicast for discovery only (`General/AllowMulticast` = spdp), so every data
    /// message is a unicast datagram on loopback. Delivery is synchronous from the receive
    /// thread in both settings (`Internal/SynchronousDeliveryLatencyBound` defaults to
    /// `inf`).
    LowLatency,
}

impl Setting {
    /// The configuration handed to `dds_create_domain`.
    pub fn config(self) -> String {
        match self {
            Self::Defaults => String::new(),
            Self::LowLatency => "<CycloneDDS><Domain><General><Interfaces>\
                 <NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/></Interfaces>\
                 <AllowMulticast>spdp</AllowMulticast></General></Domain></CycloneDDS>"
                .into(),
        }
    }

    /// The setting's name in the bench's rows.
    pub fn name(self) -> &'static str {
        match self {
            Self::Defaults => "defaults",
            Self::LowLatency => "loopback-unicast",
        }
    }
}
